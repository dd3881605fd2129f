#include "emotune/face/frontal_detector.h"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <limits>
#include <sstream>
#include <stdexcept>

#include <dlib/image_processing/frontal_face_detector.h>
#include <dlib/opencv/cv_image.h>
#include <dlib/revision.h>

#include "emotune/face/model_cache.h"
#include "frontal_detector_avx2.h"

namespace emotune {

namespace {

using Avx2Pointer = std::unique_ptr<avx2::Detector, void (*)(avx2::Detector*)>;
using avx2::frontal_detections;

#include "frontal_detector_nearby.h"

// The cached detector: a 24-byte header (magic, format version, CRC-32 and size of the
// rest) and dlib's serialized detector, in the model cache, named after dlib's version (the
// detector comes from dlib's header, compiled in).
constexpr char kFrontalMagic[8] = {'E', 'M', 'O', 'T', 'F', 'D', 'E', 'T'};
constexpr std::uint32_t kFrontalFormatVersion = 1;

std::string frontal_cache_path(const std::string& directory) {
  return (std::filesystem::path(directory) / ("frontal_detector-dlib-" + std::to_string(DLIB_MAJOR_VERSION) + "." +
                                              std::to_string(DLIB_MINOR_VERSION) + "." +
                                              std::to_string(DLIB_PATCH_VERSION) + ".bin"))
      .string();
}

// The detector from the cache in `directory`, if a valid one is there.
bool read_cached_detector(const std::string& directory, dlib::frontal_face_detector* detector) {
  const std::shared_ptr<const MappedFile> file = MappedFile::open(frontal_cache_path(directory));
  if (!file || file->size() < 24 || std::memcmp(file->data(), kFrontalMagic, 8) != 0) return false;
  std::uint32_t version = 0, crc = 0;
  std::uint64_t size = 0;
  std::memcpy(&version, file->data() + 8, 4);
  std::memcpy(&crc, file->data() + 12, 4);
  std::memcpy(&size, file->data() + 16, 8);
  if (version != kFrontalFormatVersion || size != file->size() - 24 || cache_checksum(file->data() + 24, size) != crc)
    return false;
  try {
    std::istringstream in(std::string(reinterpret_cast<const char*>(file->data()) + 24, size));
    dlib::deserialize(*detector, in);
    return true;
  } catch (const std::exception&) {
    return false;
  }
}

// dlib keeps its frontal detector compressed inside its header, and decoding it takes about
// 0.4 s; its serialized form reads in about 2 ms. So it is decoded once per user and kept
// in the model cache (never required: without one it is decoded every time), once per
// process, then copied (0.1 ms) by each detector.
dlib::frontal_face_detector cached_or_decoded_detector() {
  const std::string directory = model_cache_directory();
  dlib::frontal_face_detector detector;
  if (!directory.empty() && read_cached_detector(directory, &detector)) return detector;
  detector = dlib::get_frontal_face_detector();
  if (!directory.empty()) {
    std::ostringstream out;
    dlib::serialize(detector, out);
    const std::string payload = out.str();
    std::vector<unsigned char> bytes(24 + payload.size());
    const std::uint32_t crc = cache_checksum(payload.data(), payload.size());
    const std::uint64_t size = payload.size();
    std::memcpy(bytes.data(), kFrontalMagic, 8);
    std::memcpy(bytes.data() + 8, &kFrontalFormatVersion, 4);
    std::memcpy(bytes.data() + 12, &crc, 4);
    std::memcpy(bytes.data() + 16, &size, 8);
    std::memcpy(bytes.data() + 24, payload.data(), payload.size());
    write_cache_file(frontal_cache_path(directory), bytes);  // next time, if it can be written
  }
  return detector;
}

const dlib::frontal_face_detector& decoded_detector() {
  static const dlib::frontal_face_detector detector = cached_or_decoded_detector();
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
