#include "emotune/face/frontal_detector.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <sstream>
#include <stdexcept>

#include <dlib/image_processing/frontal_face_detector.h>
#include <dlib/opencv/cv_image.h>

#include "frontal_detector_avx2.h"

namespace emotune {

namespace {

using Avx2Pointer = std::unique_ptr<avx2::Detector, void (*)(avx2::Detector*)>;
using avx2::frontal_detections;

#include "frontal_detector_nearby.h"

// dlib keeps its frontal detector compressed inside its header, and decoding it takes about
// 0.4 s: decoded once per process, then copied (0.1 ms) by each detector.
const dlib::frontal_face_detector& decoded_detector() {
  static const dlib::frontal_face_detector detector = dlib::get_frontal_face_detector();
  return detector;
}

// The AVX2 build's copy of it, read from its serialized form (not decoded a second time).
const avx2::Detector& decoded_avx2_detector() {
  static const Avx2Pointer detector = [] {
    std::ostringstream out;
    dlib::serialize(decoded_detector(), out);
    return Avx2Pointer(avx2::new_detector(out.str()), avx2::delete_detector);
  }();
  return *detector;
}

// Its filter banks for nearby() (built once: an SVD of each filter).
const std::vector<NearbyFilterBank>& decoded_banks() {
  static const std::vector<NearbyFilterBank> banks = nearby_filter_banks(decoded_detector());
  return banks;
}

}  // namespace

bool cpu_supports_avx2() {
  static const bool supported = [] {
    __builtin_cpu_init();  // needed when called before main (from a static initializer)
    return __builtin_cpu_supports("avx2") != 0;
  }();
  return supported;
}

struct FrontalDetector::Impl {
  // Exactly one is set: the portable build, or the AVX2 build.
  std::unique_ptr<dlib::frontal_face_detector> portable;
  Avx2Pointer avx2{nullptr, avx2::delete_detector};
};

FrontalDetector::FrontalDetector(bool use_avx2) : impl_(std::make_unique<Impl>()) {
  if (use_avx2 && cpu_supports_avx2())
    impl_->avx2.reset(avx2::copy_detector(decoded_avx2_detector()));
  else
    impl_->portable = std::make_unique<dlib::frontal_face_detector>(decoded_detector());
}

FrontalDetector::FrontalDetector(const FrontalDetector& other) : FrontalDetector(other.uses_avx2()) {}

FrontalDetector& FrontalDetector::operator=(const FrontalDetector& other) {
  if (this != &other) *this = FrontalDetector(other);
  return *this;
}

FrontalDetector::FrontalDetector(FrontalDetector&&) noexcept = default;
FrontalDetector& FrontalDetector::operator=(FrontalDetector&&) noexcept = default;
FrontalDetector::~FrontalDetector() = default;

bool FrontalDetector::uses_avx2() const { return impl_->avx2 != nullptr; }

void FrontalDetector::prepare() {
  decoded_detector();
  if (cpu_supports_avx2()) decoded_avx2_detector();
}

std::vector<FrontalDetection> FrontalDetector::operator()(const cv::Mat& grey) {
  if (grey.type() != CV_8UC1) throw InvalidArgument("FrontalDetector: expected an 8-bit grey image");
  if (impl_->avx2) return avx2::detect(*impl_->avx2, grey);
  std::vector<dlib::rect_detection> found;
  (*impl_->portable)(dlib::cv_image<unsigned char>(grey), found);
  return avx2::frontal_detections(found);
}

std::vector<FrontalDetection> FrontalDetector::nearby(const cv::Mat& grey, const cv::Rect& box, const NearbyScan& scan) {
  if (grey.type() != CV_8UC1) throw InvalidArgument("FrontalDetector: expected an 8-bit grey image");
  if (box.width <= 0 || box.height <= 0) throw InvalidArgument("FrontalDetector::nearby: empty box");
  if (impl_->avx2) return avx2::nearby(*impl_->avx2, grey, box, scan);
  return detect_nearby(*impl_->portable, decoded_banks(), grey, box, scan);
}

}  // namespace emotune
