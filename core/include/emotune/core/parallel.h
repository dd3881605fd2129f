#pragma once
// A minimal work-sharing loop and progress reporting shared by the libraries and front
// ends. Written here (not TBB/OpenMP) because the libraries need only this, it must be
// cancellable from a GUI, and it keeps emotune_core free of extra dependencies.
#include <atomic>
#include <cstddef>
#include <functional>

namespace emotune {

// Called with (items done, items in all); may be called from any worker thread, but
// never concurrently with itself.
using ProgressCallback = std::function<void(std::size_t done, std::size_t total)>;

// Runs body(i) for i in [0, count) on `jobs` threads (jobs <= 0: hardware threads).
// Items are handed out one at a time in increasing order. If `cancel` is set, no new
// item starts once it becomes true. An exception thrown by body stops new items and is
// rethrown to the caller after all workers have finished.
void parallel_for(std::size_t count, int jobs, const std::function<void(std::size_t)>& body,
                  const ProgressCallback& progress = {}, const std::atomic<bool>* cancel = nullptr);

// The number of worker threads `jobs` means (jobs <= 0: std::thread::hardware_concurrency()).
int resolve_jobs(int jobs);

}  // namespace emotune
