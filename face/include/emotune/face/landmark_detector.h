#pragma once
// Face detection and 68-point landmarks (iBUG 300-W numbering) with dlib: the frontal HOG
// detector on a copy scaled to a working size, then the shape predictor at full resolution.
// The free functions here are pure (resolve_landmark_model_path reads the environment)
// and may be called from many threads at once; LandmarkDetector's rules are below it.
#include <array>
#include <memory>
#include <stdexcept>
#include <string>
#include <vector>

#include <opencv2/core.hpp>

#include "emotune/core/errors.h"

namespace emotune {

constexpr int kLandmarkCount = 68;
// 68 points in image pixel coordinates (x right, y down), iBUG 300-W order:
// 0-16 jaw, 17-21 / 22-26 brows, 27-35 nose, 36-41 / 42-47 eyes, 48-67 mouth.
using Landmarks = std::array<cv::Point2f, kLandmarkCount>;

struct DetectedFace {
  cv::Rect box;                 // detector box in image pixels (may reach past the border)
  Landmarks landmarks;
  double detection_score = 0.0;  // HOG detector confidence; 0 for a whole-image face
};

// The landmark model file is missing or unreadable; the message says how to get it
// (Debian package libdlib-data, or $EMOTUNE_LANDMARKS / --landmarks).
class LandmarkModelError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

struct LandmarkDetectorOptions {
  std::string model_path;        // empty: resolve_landmark_model_path("")
  int working_size = 800;        // HOG runs on a copy whose longer side is at most this (<= 0: full size)
  int upsample = 0;              // extra 2x pyramid-up steps of the working copy, for small faces
  bool whole_image_face = false;  // skip detection: the whole image is one face box
  // The small-face pass: unless the first pass found a portrait's face (a box at least
  // 0.3 of the image's shorter side: other people there are background), HOG runs
  // again on a copy enlarged so that faces down to `small_face` pixels wide reach its
  // 80 px window, the copy at most `pass_pixels` pixels (so the pass costs at most a few
  // first passes at the working size, whatever the photo; faces below what that copy
  // resolves stay unfound). 0: no small-face pass.
  int small_face = 36;
  // The padded pass: when no face is found yet, HOG runs on the image framed by a border
  // of a third of its size on each side (the image's mean grey), enlarged as above: a face
  // that fills the frame (an avatar, a passport crop) gets the margin the 80 px window
  // needs around a face. Cost: one scan of a copy at most `pass_pixels` pixels.
  bool padded_pass = true;
  int pass_pixels = 2'000'000;
  // The compact copy of the landmark model, made from the .dat on its first use and then
  // memory-mapped (much faster to load; docs/BENCHMARKS.md "Start-up"): kept in this folder, empty meaning
  // model_cache_directory() ($XDG_CACHE_HOME/emotune, else ~/.cache/emotune). A folder that
  // cannot be written only means the .dat is read every time.
  std::string cache_directory;
  bool use_cache = true;  // false: always read the .dat, write nothing
};

// Where a LandmarkDetector's shape predictor came from.
enum class LandmarkModelSource {
  kCache,            // the cache, valid and made from this .dat (same path, size and mtime)
  kModelFileCached,  // the .dat; the cache was missing, stale or corrupt and has been (re)written
  kModelFileOnly,    // the .dat; no cache (use_cache off, or the cache could not be written)
};

// Debian's libdlib-data file, the last place looked (see resolve_landmark_model_path).
inline constexpr const char* kDefaultLandmarkModel =
    "/usr/share/dlib/shape_predictor_68_face_landmarks.dat";
// Where a resources folder may hold its own copy (not shipped in the repository: 100 MB).
inline constexpr const char* kLandmarkModelResource = "face/shape_predictor_68_face_landmarks.dat";

// The pixels LandmarkDetector::fit reads for a face box: the box grown by half its size
// on every side (the 68-point predictor samples near the face; may reach past the border).
cv::Rect fit_neighbourhood(const cv::Rect& box);

// The grey image LandmarkDetector reads from `image` (CV_8UC1 as it is, CV_8UC3 BGR or
// CV_8UC4 BGRA converted; continuous; a CV_8UC1 continuous image shares its pixels).
// An empty image or another type throws InvalidArgument.
cv::Mat landmark_grey(const cv::Mat& image);

// The face of `faces` whose box overlaps `box` most, by intersection over union, if that
// is above 0.3 (the same face found again, say in an edited photo); else nullptr. The
// pointer is into `faces` (valid while it is).
const DetectedFace* overlapping_face(const std::vector<DetectedFace>& faces, const cv::Rect& box);
// The same for plain boxes.
const cv::Rect* overlapping_box(const std::vector<cv::Rect>& boxes, const cv::Rect& box);

// The model path the options mean: model_path when not empty, else $EMOTUNE_LANDMARKS,
// else kLandmarkModelResource in the resources folder (emotune/core/resources.h) when it
// exists, else kDefaultLandmarkModel. Does not check that the chosen file exists.
std::string resolve_landmark_model_path(const std::string& model_path);

// Thread safety: fit() is const and safe to call from many threads at once (the shape
// predictor is read-only). detect() is not: dlib's frontal detector keeps scratch state,
// so use one LandmarkDetector per thread. Copies are cheap clones for that purpose: they
// share the (large, read-only) shape predictor and build their own detector on their
// first detect().
class LandmarkDetector {
 public:
  // Loads the shape predictor: from the cache when it is valid for the .dat, else from the
  // .dat (then writing the cache). Throws LandmarkModelError naming the path when the .dat
  // is missing or not a dlib 68-point shape predictor (even when a cache of it exists).
  explicit LandmarkDetector(const LandmarkDetectorOptions& options = {});
  LandmarkDetector(const LandmarkDetector& other);
  LandmarkDetector& operator=(const LandmarkDetector& other);
  LandmarkDetector(LandmarkDetector&&) noexcept;
  LandmarkDetector& operator=(LandmarkDetector&&) noexcept;
  ~LandmarkDetector();

  // All faces in `image` (CV_8UC1 grey, CV_8UC3 BGR or CV_8UC4 BGRA; other types throw
  // InvalidArgument: convert 16-bit or float images first), largest box first:
  // the first pass on the working copy, then the small-face and padded passes when their
  // conditions hold (LandmarkDetectorOptions), a face found by two passes kept once (the
  // earlier pass's box).
  // With whole_image_face: exactly one face whose box is the whole image.
  // An empty result means no face was found.
  std::vector<DetectedFace> detect(const cv::Mat& image);
  // The faces detect() finds near `box` (a face box detect() found in an image of this size,
  // say before an edit), largest box first, with the HOG detector scanning only around it
  // (FrontalDetector::nearby on the same working copy): a few times cheaper than detect(),
  // and the same faces unless one from outside the scan wins there. Same image types.
  std::vector<DetectedFace> detect_nearby(const cv::Mat& image, const cv::Rect& box);
  // The boxes of detect_nearby alone, no landmarks fitted (for a caller that fits one).
  std::vector<cv::Rect> boxes_nearby(const cv::Mat& image, const cv::Rect& box);

  // The shape predictor alone on a given face box (what detect() runs after the HOG
  // detector), at full resolution. Same image types. Reads only the pixels within
  // fit_neighbourhood(box), so its cost does not grow with the photo. Throws
  // InvalidArgument for an empty image or another type.
  Landmarks fit(const cv::Mat& image, const cv::Rect& box) const;

  const LandmarkDetectorOptions& options() const;
  const std::string& model_path() const;  // the resolved path actually loaded
  LandmarkModelSource model_source() const;

 private:
  // The factor from the image to the HOG detector's working copy.
  double working_scale(cv::Size size) const;
  // detect() with `find(detector, working copy, scale)` as the HOG step, the landmarks
  // fitted when `fit` (else left zero).
  template <class Find>
  std::vector<DetectedFace> detect_with(const cv::Mat& image, bool fit, const Find& find);

  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace emotune
