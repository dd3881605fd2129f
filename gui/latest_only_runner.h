#pragma once
// Runs jobs on a worker thread one at a time, newest request wins: while one job runs,
// further requests replace each other and only the last one runs next. A dragged slider
// thus never queues up work and the view always catches up with the newest value.
#include <QFutureWatcher>
#include <QObject>
#include <functional>
#include <optional>

namespace emotune::studio {

class LatestOnlyRunner : public QObject {
  Q_OBJECT
 public:
  // Runs on the worker; returns what then runs on the UI thread (may be empty). An
  // exception from the job is logged and the job counts as done.
  using Job = std::function<std::function<void()>()>;

  explicit LatestOnlyRunner(QObject* parent = nullptr);
  ~LatestOnlyRunner() override;  // waits for a running job; its UI part does not run

  void request(Job job);
  // Forgets the pending job (a running one still finishes).
  void drop_pending();
  bool busy() const { return running_ || pending_.has_value(); }

 signals:
  void idle();  // after a job's UI part, when no job is pending

 private:
  void start(Job job);

  QFutureWatcher<std::function<void()>> watcher_;
  bool running_ = false;
  std::optional<Job> pending_;
};

}  // namespace emotune::studio
