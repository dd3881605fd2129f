#pragma once
// dlib's frontal HOG face detector (the detection step of LandmarkDetector), built twice:
// the portable build (SSE2, as the rest of the project), and a faster AVX2 build (see
// docs/BENCHMARKS.md). Both find the same boxes; the confidences differ by less than 1e-5
// (dlib sums some SIMD lanes in another order with AVX; no fused multiply-add; checked by
// FrontalDetector.Avx2BuildFindsTheSameFaces). The AVX2 build runs only on CPUs that have
// AVX2 (checked at run time): the binaries run on any x86-64.
#include <memory>
#include <vector>

#include <opencv2/core.hpp>

#include "emotune/core/errors.h"

namespace emotune {

struct FrontalDetection {
  cv::Rect box;             // dlib's rectangle in the searched image's pixels
  double confidence = 0.0;  // dlib's detection_confidence
};

// Which part of the image pyramid FrontalDetector::nearby scans around a box.
struct NearbyScan {
  // Pyramid levels below (smaller boxes) and above (larger boxes) the one whose boxes' size
  // is nearest the box's: edits that move a face's box mostly enlarge it.
  int levels_below = 1, levels_above = 2;
  int cells = 2;  // window positions on each side of the one nearest the box's centre, in HOG cells
};

// True when this CPU runs the AVX2 build (the CPU has AVX2). Safe from any thread.
bool cpu_supports_avx2();

// One detector with its own scratch state: not thread safe, use one per thread. Copies are
// cheap (dlib's detector is read once per process from the model cache, or decoded from
// dlib's header, which then writes the cache; then copied; start-up costs in
// docs/BENCHMARKS.md "Start-up").
class FrontalDetector {
 public:
  // The AVX2 build when `use_avx2` and the CPU supports it, else the portable build.
  explicit FrontalDetector(bool use_avx2 = true);
  FrontalDetector(const FrontalDetector& other);
  FrontalDetector& operator=(const FrontalDetector& other);
  FrontalDetector(FrontalDetector&&) noexcept;
  FrontalDetector& operator=(FrontalDetector&&) noexcept;
  ~FrontalDetector();

  // The faces dlib's frontal_face_detector finds in `grey` (CV_8UC1; other types throw
  // InvalidArgument), in dlib's order.
  std::vector<FrontalDetection> operator()(const cv::Mat& grey);
  // The faces operator()(grey) finds near `box` (in grey's pixels, say a face it found
  // before an edit; requires a non-empty box, else InvalidArgument), from the window
  // positions of `scan` only: the same pyramid, features,
  // scores (to the bit) and non-max suppression, on crops of the levels. It misses what
  // operator() finds elsewhere (other faces, boxes of levels further off), so a box it
  // returns can differ from operator()'s when a detection outside the scan wins there
  // (eval-edit counts how often). Same types as operator().
  std::vector<FrontalDetection> nearby(const cv::Mat& grey, const cv::Rect& box, const NearbyScan& scan = {});
  bool uses_avx2() const;

  // Decodes dlib's detector (and builds the AVX2 one) now rather than on the first
  // construction: for start-up work on another thread. Safe to call from any thread.
  static void prepare();

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace emotune
