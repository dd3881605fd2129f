#pragma once
// A minimal work-sharing loop and progress reporting shared by the libraries and front
// ends. Written here (not TBB/OpenMP) because the libraries need only this, it must be
// cancellable from a GUI, and it keeps emotune_core free of extra dependencies.
//
// Thread safety: parallel_for may be called from any thread, several calls at once.
#include <atomic>
#include <cstddef>
#include <functional>

namespace emotune {

// Called with (items done, items in all); may be called from any worker thread, but
// never concurrently with itself.
using ProgressCallback = std::function<void(std::size_t done, std::size_t total)>;

// Runs body(i) for i in [0, count) on min(resolve_jobs(jobs), count) threads; with one
// thread everything runs on the caller's thread. Items are handed out one at a time in
// increasing order. If `cancel` is set, no new item starts once it becomes true.
// requires: body is safe to call concurrently for different i.
// ensures: on return every started item has finished; progress(done, count) follows
//   each item that finished without throwing.
// throws: the first exception body threw (later ones are dropped); it stops new items
//   and is rethrown after all workers have finished.
void parallel_for(std::size_t count, int jobs, const std::function<void(std::size_t)>& body,
                  const ProgressCallback& progress = {}, const std::atomic<bool>* cancel = nullptr);

// The number of worker threads `jobs` means: jobs itself when positive, else
// std::thread::hardware_concurrency() (1 when that is unknown). Always >= 1.
int resolve_jobs(int jobs);

}  // namespace emotune
