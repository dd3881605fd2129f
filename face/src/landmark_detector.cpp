#include "emotune/face/landmark_detector.h"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <filesystem>
#include <future>
#include <optional>
#include <stdexcept>

#include <dlib/image_processing.h>
#include <dlib/opencv/cv_image.h>
#include <opencv2/imgproc.hpp>

#include "emotune/core/resources.h"
#include "emotune/face/frontal_detector.h"
#include "emotune/face/model_cache.h"
#include "shape_predictor.h"

namespace emotune {

cv::Rect fit_neighbourhood(const cv::Rect& box) {
  return {box.x - box.width / 2, box.y - box.height / 2, 2 * box.width, 2 * box.height};
}

// dlib works on grey intensities here (the detector and predictor both use them).
cv::Mat landmark_grey(const cv::Mat& image) {
  if (image.empty()) throw InvalidArgument("LandmarkDetector: empty image");
  cv::Mat grey;
  switch (image.type()) {
    case CV_8UC1: grey = image; break;
    case CV_8UC3: cv::cvtColor(image, grey, cv::COLOR_BGR2GRAY); break;
    case CV_8UC4: cv::cvtColor(image, grey, cv::COLOR_BGRA2GRAY); break;
    default:
      throw InvalidArgument(
          "LandmarkDetector: expected an 8-bit grey, BGR or BGRA image (convert 16-bit or float first)");
  }
  return grey.isContinuous() ? grey : grey.clone();
}

std::string resolve_landmark_model_path(const std::string& model_path) {
  if (!model_path.empty()) return model_path;
  const std::filesystem::path shipped = shipped_resource(kLandmarkModelResource, "EMOTUNE_LANDMARKS");
  return shipped.empty() ? std::string(kDefaultLandmarkModel) : shipped.string();
}

namespace {

using detail::ShapePredictor;

Landmarks fit_grey(const ShapePredictor& predictor, const cv::Mat& grey, const cv::Rect& box,
                   cv::Point origin = {0, 0}) {
  const dlib::cv_image<unsigned char> img(grey);
  const dlib::rectangle rect(box.x - origin.x, box.y - origin.y, box.x - origin.x + box.width - 1,
                             box.y - origin.y + box.height - 1);
  Landmarks out = predictor(img, rect);
  for (cv::Point2f& p : out) p += cv::Point2f(static_cast<float>(origin.x), static_cast<float>(origin.y));
  return out;
}

}  // namespace

struct LandmarkDetector::Impl {
  LandmarkDetectorOptions options;
  std::string model_path;
  std::shared_ptr<const ShapePredictor> predictor;
  LandmarkModelSource source = LandmarkModelSource::kModelFileOnly;
  // Made on the first detect(): its scratch state is per detector, and copies that only
  // fit() (FaceEditor's verifier) stay small.
  std::optional<FrontalDetector> detector;
};

LandmarkDetector::LandmarkDetector(const LandmarkDetectorOptions& options) : impl_(std::make_unique<Impl>()) {
  impl_->options = options;
  impl_->model_path = resolve_landmark_model_path(options.model_path);
  // The frontal detector is decoded on another core while the shape predictor loads: the
  // two take about 0.4 s each at start-up.
  std::future<void> decoding;
  if (!options.whole_image_face) decoding = std::async(std::launch::async, FrontalDetector::prepare);
  detail::LoadedPredictor loaded = detail::load_shape_predictor(
      impl_->model_path, options.use_cache ? resolve_model_cache_directory(options.cache_directory) : std::string());
  impl_->predictor = std::move(loaded.predictor);
  impl_->source = loaded.source;
}

// A clone shares the read-only predictor and builds its own detector (its scratch state
// is what makes detect() thread-unsafe).
LandmarkDetector::LandmarkDetector(const LandmarkDetector& other) : impl_(std::make_unique<Impl>()) {
  impl_->options = other.impl_->options;
  impl_->model_path = other.impl_->model_path;
  impl_->predictor = other.impl_->predictor;
  impl_->source = other.impl_->source;
}

LandmarkDetector& LandmarkDetector::operator=(const LandmarkDetector& other) {
  if (this != &other) *this = LandmarkDetector(other);
  return *this;
}

LandmarkDetector::LandmarkDetector(LandmarkDetector&&) noexcept = default;
LandmarkDetector& LandmarkDetector::operator=(LandmarkDetector&&) noexcept = default;
LandmarkDetector::~LandmarkDetector() = default;

const LandmarkDetectorOptions& LandmarkDetector::options() const { return impl_->options; }
const std::string& LandmarkDetector::model_path() const { return impl_->model_path; }
LandmarkModelSource LandmarkDetector::model_source() const { return impl_->source; }

namespace {
// The element of `items` whose box (box_of) overlaps `box` most, by IoU, if above 0.3.
template <class T, class BoxOf>
const T* best_overlap(const std::vector<T>& items, const cv::Rect& box, const BoxOf& box_of) {
  const T* best = nullptr;
  double best_overlap = 0.3;
  for (const T& item : items) {
    const cv::Rect& b = box_of(item);
    const double inter = (b & box).area();
    const double iou = inter / (b.area() + box.area() - inter);
    if (iou > best_overlap) best_overlap = iou, best = &item;
  }
  return best;
}
}  // namespace

const DetectedFace* overlapping_face(const std::vector<DetectedFace>& faces, const cv::Rect& box) {
  return best_overlap(faces, box, [](const DetectedFace& f) -> const cv::Rect& { return f.box; });
}

const cv::Rect* overlapping_box(const std::vector<cv::Rect>& boxes, const cv::Rect& box) {
  return best_overlap(boxes, box, [](const cv::Rect& b) -> const cv::Rect& { return b; });
}

Landmarks LandmarkDetector::fit(const cv::Mat& image, const cv::Rect& box) const {
  const cv::Rect around = fit_neighbourhood(box) & cv::Rect(0, 0, image.cols, image.rows);
  if (around.empty()) return fit_grey(*impl_->predictor, landmark_grey(image), box);
  return fit_grey(*impl_->predictor, landmark_grey(image(around)), box, around.tl());
}

double LandmarkDetector::working_scale(cv::Size size) const {
  const int longer = std::max(size.width, size.height);
  double scale = 1.0;
  if (impl_->options.working_size > 0 && longer > impl_->options.working_size)
    scale = static_cast<double>(impl_->options.working_size) / longer;
  return scale * std::pow(2.0, std::max(0, impl_->options.upsample));
}

namespace {
// FrontalDetector::nearby around `box` (image pixels) as detect_with's HOG step.
auto nearby_finder(const cv::Rect& box) {
  return [box](FrontalDetector& detector, const cv::Mat& work, double scale) {
    const cv::Rect scaled(static_cast<int>(std::lround(box.x * scale)), static_cast<int>(std::lround(box.y * scale)),
                          std::max(1, static_cast<int>(std::lround(box.width * scale))),
                          std::max(1, static_cast<int>(std::lround(box.height * scale))));
    return detector.nearby(work, scaled);
  };
}
}  // namespace

namespace {
// A portrait: its largest face is at least 0.3 of the image's shorter side (LFW's faces
// are 0.35-0.5 of theirs). Other people in such a photo are in the background.
bool is_portrait(const std::vector<DetectedFace>& faces, cv::Size size) {
  int widest = 0;
  for (const DetectedFace& f : faces) widest = std::max(widest, f.box.width);
  return widest >= 0.3 * std::min(size.width, size.height);
}

// The factor that enlarges an image of `size` so faces `small_face` px wide fill dlib's
// 80 px window, at most so far that the copy has `pass_pixels` pixels.
double small_face_scale(cv::Size size, int small_face, int pass_pixels) {
  constexpr double kWindow = 80.0;  // dlib's frontal detector window, in pixels
  const double wanted = kWindow / std::max(small_face, 1);
  return std::min(wanted, std::sqrt(static_cast<double>(pass_pixels) / size.area()));
}

// The faces of `extra` that no face of `faces` overlaps (overlapping_face), appended.
void add_new_faces(std::vector<DetectedFace>& faces, std::vector<DetectedFace> extra) {
  for (DetectedFace& f : extra)
    if (!overlapping_face(faces, f.box)) faces.push_back(std::move(f));
}

// The HOG detector on `grey` scaled by `scale`, boxes in grey's pixels, landmarks fitted.
std::vector<DetectedFace> scaled_pass(FrontalDetector& detector, const ShapePredictor& predictor, const cv::Mat& grey,
                                      double scale, cv::Point offset = {0, 0}, const cv::Mat* fit_on = nullptr) {
  cv::Mat work;
  cv::resize(grey, work, cv::Size(), scale, scale, scale < 1.0 ? cv::INTER_AREA : cv::INTER_LINEAR);
  std::vector<DetectedFace> faces;
  for (const FrontalDetection& d : detector(work)) {
    const cv::Rect& r = d.box;
    const cv::Rect box(static_cast<int>(std::lround(r.x / scale)) - offset.x,
                       static_cast<int>(std::lround(r.y / scale)) - offset.y,
                       static_cast<int>(std::lround(r.width / scale)), static_cast<int>(std::lround(r.height / scale)));
    faces.push_back({box, fit_grey(predictor, fit_on ? *fit_on : grey, box), d.confidence});
  }
  return faces;
}
}  // namespace

std::vector<DetectedFace> LandmarkDetector::detect(const cv::Mat& image) {
  std::vector<DetectedFace> faces =
      detect_with(image, true, [](FrontalDetector& detector, const cv::Mat& work, double) { return detector(work); });
  const LandmarkDetectorOptions& o = impl_->options;
  if (o.whole_image_face) return faces;
  const cv::Mat grey = landmark_grey(image);
  const double first_scale = working_scale(grey.size());
  // Both passes only where the first one leaves room for faces it cannot see: a portrait
  // (an LFW photo) costs what it cost before.
  if (o.small_face > 0 && !is_portrait(faces, grey.size())) {
    const double scale = small_face_scale(grey.size(), o.small_face, o.pass_pixels);
    if (scale > 1.2 * first_scale) add_new_faces(faces, scaled_pass(*impl_->detector, *impl_->predictor, grey, scale));
  }
  if (o.padded_pass && faces.empty()) {
    const int pad_x = grey.cols / 3, pad_y = grey.rows / 3;
    cv::Mat padded;
    cv::copyMakeBorder(grey, padded, pad_y, pad_y, pad_x, pad_x, cv::BORDER_CONSTANT, cv::mean(grey));
    // A face that fills the frame is about as wide as the image.
    const int face = std::max(std::min(grey.cols, grey.rows), std::max(o.small_face, 1));
    const double scale = std::max(first_scale, small_face_scale(padded.size(), face, o.pass_pixels));
    add_new_faces(faces, scaled_pass(*impl_->detector, *impl_->predictor, padded, scale, {pad_x, pad_y}, &grey));
  }
  std::stable_sort(faces.begin(), faces.end(),
                   [](const DetectedFace& a, const DetectedFace& b) { return a.box.area() > b.box.area(); });
  return faces;
}

std::vector<DetectedFace> LandmarkDetector::detect_nearby(const cv::Mat& image, const cv::Rect& box) {
  return detect_with(image, true, nearby_finder(box));
}

std::vector<cv::Rect> LandmarkDetector::boxes_nearby(const cv::Mat& image, const cv::Rect& box) {
  std::vector<cv::Rect> boxes;
  for (const DetectedFace& f : detect_with(image, false, nearby_finder(box))) boxes.push_back(f.box);
  return boxes;
}

template <class Find>
std::vector<DetectedFace> LandmarkDetector::detect_with(const cv::Mat& image, bool fit, const Find& find) {
  const cv::Mat grey = landmark_grey(image);
  std::vector<DetectedFace> faces;
  if (impl_->options.whole_image_face) {
    const cv::Rect box(0, 0, grey.cols, grey.rows);
    faces.push_back({box, fit ? fit_grey(*impl_->predictor, grey, box) : Landmarks{}, 0.0});
    return faces;
  }
  const double scale = working_scale(grey.size());
  cv::Mat work = grey;
  if (scale != 1.0)
    cv::resize(grey, work, cv::Size(), scale, scale, scale < 1.0 ? cv::INTER_AREA : cv::INTER_LINEAR);

  if (!impl_->detector) impl_->detector.emplace();
  for (const FrontalDetection& d : find(*impl_->detector, work, scale)) {
    const cv::Rect& r = d.box;
    const cv::Rect box(static_cast<int>(std::lround(r.x / scale)), static_cast<int>(std::lround(r.y / scale)),
                       static_cast<int>(std::lround(r.width / scale)), static_cast<int>(std::lround(r.height / scale)));
    faces.push_back({box, fit ? fit_grey(*impl_->predictor, grey, box) : Landmarks{}, d.confidence});
  }
  std::stable_sort(faces.begin(), faces.end(),
                   [](const DetectedFace& a, const DetectedFace& b) { return a.box.area() > b.box.area(); });
  return faces;
}

}  // namespace emotune
