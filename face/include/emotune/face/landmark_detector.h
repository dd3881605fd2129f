#pragma once
// Face detection and 68-point landmarks (iBUG 300-W numbering) with dlib: the frontal HOG
// detector on a copy scaled to a working size, then the shape predictor at full resolution.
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
  std::string model_path;        // empty: $EMOTUNE_LANDMARKS, else kDefaultLandmarkModel
  int working_size = 800;        // HOG runs on a copy whose longer side is at most this (<= 0: full size)
  int upsample = 0;              // extra 2x pyramid-up steps of the working copy, for small faces
  bool whole_image_face = false;  // skip detection: the whole image is one face box
};

inline constexpr const char* kDefaultLandmarkModel =
    "/usr/share/dlib/shape_predictor_68_face_landmarks.dat";

// The pixels LandmarkDetector::fit reads for a face box: the box grown by half its size
// on every side (the 68-point predictor samples near the face; may reach past the border).
cv::Rect fit_neighbourhood(const cv::Rect& box);

// The grey image LandmarkDetector reads from `image` (CV_8UC1 as it is, CV_8UC3 BGR or
// CV_8UC4 BGRA converted; continuous). Other types throw InvalidArgument.
cv::Mat landmark_grey(const cv::Mat& image);

// The face of `faces` whose box overlaps `box` most, by intersection over union, if that
// is above 0.3 (the same face found again, say in an edited photo); else nullptr.
const DetectedFace* overlapping_face(const std::vector<DetectedFace>& faces, const cv::Rect& box);
// The same for plain boxes.
const cv::Rect* overlapping_box(const std::vector<cv::Rect>& boxes, const cv::Rect& box);

// The model path the options mean: options.model_path, else $EMOTUNE_LANDMARKS, else
// kDefaultLandmarkModel. Does not check that the file exists.
std::string resolve_landmark_model_path(const std::string& model_path);

// Thread safety: fit() is const and safe to call from many threads at once (the shape
// predictor is read-only). detect() is not: dlib's frontal detector keeps scratch state,
// so use one LandmarkDetector per thread. Copies are cheap clones for that purpose: they
// share the (large, read-only) shape predictor and build their own detector on their
// first detect().
class LandmarkDetector {
 public:
  // Loads the shape predictor. Throws LandmarkModelError naming the path when it is
  // missing or not a dlib 68-point shape predictor.
  explicit LandmarkDetector(const LandmarkDetectorOptions& options = {});
  LandmarkDetector(const LandmarkDetector& other);
  LandmarkDetector& operator=(const LandmarkDetector& other);
  LandmarkDetector(LandmarkDetector&&) noexcept;
  LandmarkDetector& operator=(LandmarkDetector&&) noexcept;
  ~LandmarkDetector();

  // All faces in `image` (CV_8UC1 grey, CV_8UC3 BGR or CV_8UC4 BGRA; other types throw
  // InvalidArgument: convert 16-bit or float images first), largest box first.
  // With whole_image_face: exactly one face whose box is the whole image.
  // An empty result means no face was found.
  std::vector<DetectedFace> detect(const cv::Mat& image);
  // The faces detect() finds near `box` (a face box detect() found in an image of this size,
  // say before an edit), with the HOG detector scanning only around it
  // (FrontalDetector::nearby on the same working copy): a few times cheaper than detect(),
  // and the same faces unless one from outside the scan wins there. Same image types.
  std::vector<DetectedFace> detect_nearby(const cv::Mat& image, const cv::Rect& box);
  // The boxes of detect_nearby alone, no landmarks fitted (for a caller that fits one).
  std::vector<cv::Rect> boxes_nearby(const cv::Mat& image, const cv::Rect& box);

  // The shape predictor alone on a given face box (what detect() runs after the HOG
  // detector), at full resolution. Same image types. Reads only the pixels within
  // fit_neighbourhood(box), so its cost does not grow with the photo.
  Landmarks fit(const cv::Mat& image, const cv::Rect& box) const;

  const LandmarkDetectorOptions& options() const;
  const std::string& model_path() const;  // the resolved path actually loaded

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
