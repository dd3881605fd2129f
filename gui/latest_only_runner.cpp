#include "latest_only_runner.h"

#include <QtConcurrent>

namespace emotune::studio {

LatestOnlyRunner::LatestOnlyRunner(QObject* parent) : QObject(parent) {
  connect(&watcher_, &QFutureWatcher<std::function<void()>>::finished, this, [this] {
    const std::function<void()> then = watcher_.future().result();
    // The UI part first, so the next job finds the UI done with what this one made; a
    // request made meanwhile becomes the pending one.
    if (then) then();
    running_ = false;
    if (pending_) {
      start(std::move(*pending_));
      pending_.reset();
    }
    if (!busy()) emit idle();
  });
}

LatestOnlyRunner::~LatestOnlyRunner() {
  watcher_.disconnect(this);
  watcher_.waitForFinished();
}

void LatestOnlyRunner::request(Job job) {
  if (running_)
    pending_ = std::move(job);
  else
    start(std::move(job));
}

void LatestOnlyRunner::drop_pending() { pending_.reset(); }

void LatestOnlyRunner::start(Job job) {
  running_ = true;
  watcher_.setFuture(QtConcurrent::run([job = std::move(job)]() -> std::function<void()> {
    try {
      return job();
    } catch (const std::exception& e) {
      qWarning("Emotune Studio: background job failed: %s", e.what());
      return {};
    }
  }));
}

}  // namespace emotune::studio
