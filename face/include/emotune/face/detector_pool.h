#pragma once
// Landmark detectors for worker threads: LandmarkDetector::detect is not thread safe
// (dlib's detector keeps scratch state), so each worker borrows its own clone.
//
// Thread safety: a Lease may be taken and returned from many threads at once (the pool
// locks); each Lease and its detector belong to one thread. The pool must outlive its leases.
#include <mutex>
#include <vector>

#include "emotune/face/landmark_detector.h"

namespace emotune {

class DetectorPool {
 public:
  // max(size, 1) clones of `prototype` (cheap: they share the shape predictor).
  DetectorPool(const LandmarkDetector& prototype, int size)
      : prototype_(prototype), free_(static_cast<std::size_t>(size > 0 ? size : 1), prototype) {}

  // Borrows a detector for its lifetime and returns it however the scope ends. A lease
  // when every clone is out makes another clone of the prototype (kept in the pool after),
  // so `size` is the number of leases expected at once, not a limit: nothing waits.
  class Lease {
   public:
    explicit Lease(DetectorPool& pool) : pool_(pool), detector_(pool.take()) {}
    ~Lease() { pool_.give_back(std::move(detector_)); }
    Lease(const Lease&) = delete;
    Lease& operator=(const Lease&) = delete;
    LandmarkDetector& detector() { return detector_; }

   private:
    DetectorPool& pool_;
    LandmarkDetector detector_;
  };

 private:
  LandmarkDetector take() {
    std::lock_guard<std::mutex> lock(mutex_);
    if (free_.empty()) return prototype_;
    LandmarkDetector d = std::move(free_.back());
    free_.pop_back();
    return d;
  }
  void give_back(LandmarkDetector d) {
    std::lock_guard<std::mutex> lock(mutex_);
    free_.push_back(std::move(d));
  }

  const LandmarkDetector prototype_;
  std::mutex mutex_;
  std::vector<LandmarkDetector> free_;
};

}  // namespace emotune
