// The AVX2 build of dlib's frontal detector (frontal_detector_avx2.h).
//
// dlib is header code, so this file compiles its detector a second time, for AVX2. Two
// precautions keep these functions from replacing the portable ones at link time, which
// would crash CPUs without AVX2: every dlib name is renamed (the macro below puts dlib in
// namespace emotune_dlib_avx2, so its template instances get names of their own), and the
// standard and OpenCV headers are included first, outside the AVX2 region, so their
// inline functions (shared with every other file) stay portable. dlib's own SIMD switches
// are set by hand because GCC's target pragma does not define __AVX2__ in C++. No FMA:
// the products and sums are the portable build's (a few SIMD sums run in another order,
// so confidences may differ by about 1e-6; the boxes are the same). The list below is every
// standard header dlib's detector includes (g++ -H); the ctest frontal_detector_avx2_isolation
// fails if AVX code ever reaches a function outside the renamed names.
#include <algorithm>
#include <array>
#include <atomic>
#include <cassert>
#include <chrono>
#include <climits>
#include <cmath>
#include <complex>
#include <condition_variable>
#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <ctime>
#include <deque>
#include <exception>
#include <forward_list>
#include <fstream>
#include <functional>
#include <future>
#include <iomanip>
#include <iostream>
#include <istream>
#include <iterator>
#include <limits>
#include <list>
#include <locale>
#include <map>
#include <memory>
#include <mutex>
#include <new>
#include <numeric>
#include <optional>
#include <ostream>
#include <queue>
#include <random>
#include <set>
#include <sstream>
#include <stack>
#include <stdexcept>
#include <streambuf>
#include <string>
#include <thread>
#include <tuple>
#include <type_traits>
#include <typeinfo>
#include <unordered_map>
#include <unordered_set>
#include <utility>
#include <variant>
#include <vector>

#include <opencv2/core/core.hpp>
#include <opencv2/core/types_c.h>

#include "frontal_detector_avx2.h"

#if defined(__clang__)  // clang ignores GCC's target pragma; this is its equivalent
#pragma clang attribute push(__attribute__((target("avx2"))), apply_to = function)
#else
#pragma GCC push_options
#pragma GCC target("avx2")
#endif
#define DLIB_HAVE_SSE2
#define DLIB_HAVE_SSE3
#define DLIB_HAVE_SSE41
#define DLIB_HAVE_AVX
#define DLIB_HAVE_AVX2
#define dlib emotune_dlib_avx2
#include <dlib/image_processing/frontal_face_detector.h>
#include <dlib/opencv/cv_image.h>

namespace emotune::avx2 {

#include "frontal_detector_nearby.h"

struct Detector {
  dlib::frontal_face_detector detector;
  std::vector<NearbyFilterBank> banks;  // for nearby(): built once, copied with the detector
};

Detector* new_detector(const std::string& serialized) {
  auto d = std::make_unique<Detector>();
  std::istringstream in(serialized);
  dlib::deserialize(d->detector, in);
  d->banks = nearby_filter_banks(d->detector);
  return d.release();
}

Detector* copy_detector(const Detector& detector) { return new Detector(detector); }

void delete_detector(Detector* detector) { delete detector; }

std::vector<FrontalDetection> detect(Detector& detector, const cv::Mat& grey) {
  std::vector<dlib::rect_detection> found;
  detector.detector(dlib::cv_image<unsigned char>(grey), found);
  return frontal_detections(found);
}

std::vector<FrontalDetection> nearby(Detector& detector, const cv::Mat& grey, const cv::Rect& box,
                                     const NearbyScan& scan) {
  return detect_nearby(detector.detector, detector.banks, grey, box, scan);
}

}  // namespace emotune::avx2

#undef dlib
#if defined(__clang__)
#pragma clang attribute pop
#else
#pragma GCC pop_options
#endif
