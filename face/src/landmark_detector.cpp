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

#include "emotune/core/safe_file.h"
#include "emotune/face/frontal_detector.h"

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
  if (const char* env = std::getenv("EMOTUNE_LANDMARKS"); env && *env) return env;
  return kDefaultLandmarkModel;
}

namespace {

const char* const kHowToGet =
    "install the Debian package libdlib-data (apt-get install libdlib-data), or point "
    "--landmarks / $EMOTUNE_LANDMARKS at dlib's shape_predictor_68_face_landmarks.dat";

// dlib's shape_predictor, read from its file and evaluated here (hand-written because
// dlib's loop waits on each of its 7,500 scattered leaf reads, 3.6 ms per face on this
// machine, and rounds the landmarks to whole pixels): the same cascade, the trees walked
// first and their leaves summed with the next ones prefetched, sub-pixel results. Each
// level's splits and leaves are packed into two flat arrays (dlib allocates each of the
// 120,000 leaves on its own), which halves the cache and TLB misses; the arithmetic and
// its order are dlib's, so the landmarks are the same to the bit.
struct ShapePredictor {
  struct Split {
    std::uint32_t idx1, idx2;  // feature pixels compared
    float thresh;
  };
  struct Level {
    std::vector<unsigned long> anchor_idx;
    std::vector<dlib::vector<float, 2>> deltas;
    std::size_t trees = 0, splits_per_tree = 0;  // full trees: splits_per_tree + 1 leaves each
    std::vector<Split> splits;                   // tree t's at t * splits_per_tree
    std::vector<float> leaves;                   // tree t's leaf l at (t * (splits_per_tree + 1) + l) * values
  };
  dlib::matrix<float, 0, 1> initial_shape;
  std::vector<Level> levels;

  std::size_t num_parts() const { return static_cast<std::size_t>(initial_shape.size() / 2); }

  Landmarks operator()(const dlib::cv_image<unsigned char>& image, const dlib::rectangle& rect) const {
    dlib::matrix<float, 0, 1> shape = initial_shape;
    std::vector<float> pixels;
    std::vector<const float*> leaves;
    const std::size_t values = static_cast<std::size_t>(shape.size());
    for (const Level& level : levels) {
      dlib::impl::extract_feature_pixel_values(image, rect, shape, initial_shape, level.anchor_idx, level.deltas,
                                               pixels);
      const std::size_t depth = level.splits_per_tree;
      leaves.resize(level.trees);
      for (std::size_t t = 0; t < level.trees; ++t) {
        if (t + 4 < level.trees) {
          const char* ahead = reinterpret_cast<const char*>(&level.splits[(t + 4) * depth]);
          for (std::size_t b = 0; b < depth * sizeof(Split); b += 64) __builtin_prefetch(ahead + b);
        }
        const Split* splits = &level.splits[t * depth];
        std::size_t node = 0;
        while (node < depth)
          node = pixels[splits[node].idx1] - pixels[splits[node].idx2] > splits[node].thresh ? 2 * node + 1
                                                                                              : 2 * node + 2;
        leaves[t] = &level.leaves[(t * (depth + 1) + node - depth) * values];
        for (std::size_t k = 0; k < values; k += 16) __builtin_prefetch(leaves[t] + k);
      }
      float* out = &shape(0);
      for (const float* leaf : leaves)
        for (std::size_t k = 0; k < values; ++k) out[k] += leaf[k];
    }
    const dlib::point_transform_affine to_image = dlib::impl::unnormalizing_tform(rect);
    Landmarks landmarks;
    for (int i = 0; i < kLandmarkCount; ++i) {
      const dlib::vector<double, 2> p = to_image(dlib::impl::location(shape, static_cast<unsigned long>(i)));
      landmarks[i] = cv::Point2f(static_cast<float>(p.x()), static_cast<float>(p.y()));
    }
    return landmarks;
  }
};

// One cascade level of dlib's trees in ShapePredictor's flat layout. Throws
// dlib::serialization_error for trees that are not full and of one size, or feature
// indices that do not fit.
ShapePredictor::Level pack_level(const std::vector<dlib::impl::regression_tree>& forest, std::size_t values) {
  ShapePredictor::Level level;
  level.trees = forest.size();
  level.splits_per_tree = forest.empty() ? 0 : forest[0].splits.size();
  level.splits.reserve(level.trees * level.splits_per_tree);
  level.leaves.reserve(level.trees * (level.splits_per_tree + 1) * values);
  for (const dlib::impl::regression_tree& tree : forest) {
    if (tree.splits.size() != level.splits_per_tree || tree.leaf_values.size() != level.splits_per_tree + 1)
      throw dlib::serialization_error("regression trees of different sizes");
    for (const dlib::impl::split_feature& s : tree.splits) {
      if (s.idx1 > UINT32_MAX || s.idx2 > UINT32_MAX) throw dlib::serialization_error("split feature index too large");
      level.splits.push_back({static_cast<std::uint32_t>(s.idx1), static_cast<std::uint32_t>(s.idx2), s.thresh});
    }
    for (const dlib::matrix<float, 0, 1>& leaf : tree.leaf_values) {
      if (static_cast<std::size_t>(leaf.size()) != values) throw dlib::serialization_error("leaf of the wrong size");
      level.leaves.insert(level.leaves.end(), &leaf(0), &leaf(0) + values);
    }
  }
  return level;
}

std::shared_ptr<const ShapePredictor> load_predictor(const std::string& path) {
  const std::string problem = input_file_problem(path);  // a folder or pipe is named, never opened
  if (problem == "no such file") throw LandmarkModelError("landmark model '" + path + "' not found: " + kHowToGet);
  if (!problem.empty()) throw LandmarkModelError("landmark model '" + path + "' " + problem);
  auto predictor = std::make_shared<ShapePredictor>();
  try {
    int version = 0;  // the layout of dlib's deserialize(shape_predictor&)
    std::vector<std::vector<dlib::impl::regression_tree>> forests;
    std::vector<std::vector<unsigned long>> anchor_idx;
    std::vector<std::vector<dlib::vector<float, 2>>> deltas;
    dlib::deserialize(path) >> version >> predictor->initial_shape >> forests >> anchor_idx >> deltas;
    if (version != 1) throw dlib::serialization_error("unexpected shape_predictor version " + std::to_string(version));
    if (forests.size() != anchor_idx.size() || forests.size() != deltas.size())
      throw dlib::serialization_error("inconsistent cascade levels");
    for (std::size_t i = 0; i < forests.size(); ++i) {
      predictor->levels.push_back(pack_level(forests[i], static_cast<std::size_t>(predictor->initial_shape.size())));
      predictor->levels.back().anchor_idx = std::move(anchor_idx[i]);
      predictor->levels.back().deltas = std::move(deltas[i]);
      std::vector<dlib::impl::regression_tree>().swap(forests[i]);  // at most one level held twice
    }
  } catch (const std::exception& e) {
    throw LandmarkModelError("landmark model '" + path + "' is not a readable dlib shape predictor (" +
                             e.what() + "): " + kHowToGet);
  }
  if (predictor->num_parts() != static_cast<std::size_t>(kLandmarkCount))
    throw LandmarkModelError("landmark model '" + path + "' predicts " + std::to_string(predictor->num_parts()) +
                             " points, not 68: " + kHowToGet);
  return predictor;
}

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
  impl_->predictor = load_predictor(impl_->model_path);
}

// A clone shares the read-only predictor and builds its own detector (its scratch state
// is what makes detect() thread-unsafe).
LandmarkDetector::LandmarkDetector(const LandmarkDetector& other) : impl_(std::make_unique<Impl>()) {
  impl_->options = other.impl_->options;
  impl_->model_path = other.impl_->model_path;
  impl_->predictor = other.impl_->predictor;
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

std::vector<DetectedFace> LandmarkDetector::detect(const cv::Mat& image) {
  return detect_with(image, true, [](FrontalDetector& detector, const cv::Mat& work, double) { return detector(work); });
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
