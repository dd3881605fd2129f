#include "emotune/face/face_editor.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <utility>

#include "emotune/face/edit_obstacle.h"
#include "emotune/face/landmark_plausibility.h"
#include "emotune/face/mouth_appearance.h"

namespace emotune {

FaceWarp landmark_warp(const Landmarks& detected, const Landmarks& moved, cv::Size image_size) {
  FaceWarp warp;
  warp.region = face_warp_region(std::vector<cv::Point2f>(detected.begin(), detected.end()), image_size);
  for (int i = 0; i < kLandmarkCount; ++i) {
    if (i == 60 || i == 64) continue;
    warp.source.push_back(detected[static_cast<std::size_t>(i)]);
    warp.target.push_back(i <= 16 ? detected[static_cast<std::size_t>(i)] : moved[static_cast<std::size_t>(i)]);
  }
  return warp;
}

cv::Mat detection_image(const cv::Mat& image) {
  if (image.depth() == CV_8U) return image;
  cv::Mat eight_bit;
  image.convertTo(eight_bit, CV_8U, image.depth() == CV_16U ? 1.0 / 257.0 : 255.0);
  return eight_bit;
}

FaceEditor::FaceEditor(Photo photo, std::shared_ptr<const FaceModel> model, LandmarkDetector& detector)
    : photo_(std::move(photo)), model_(std::move(model)), verifier_(detector), cache_(std::make_unique<GainCache>()) {
  detection_ = detection_image(photo_.pixels);
  score_faces(detector.detect(detection_));
}

FaceEditor::FaceEditor(Photo photo, std::shared_ptr<const FaceModel> model, std::vector<DetectedFace> faces,
                       std::optional<LandmarkDetector> verifier)
    : photo_(std::move(photo)), model_(std::move(model)), verifier_(std::move(verifier)),
      cache_(std::make_unique<GainCache>()) {
  detection_ = detection_image(photo_.pixels);
  score_faces(std::move(faces));
}

FaceEditor::FaceEditor(FaceEditor&&) noexcept = default;
FaceEditor& FaceEditor::operator=(FaceEditor&&) noexcept = default;
FaceEditor::~FaceEditor() = default;

FaceEditor FaceEditor::open(const std::filesystem::path& file, std::shared_ptr<const FaceModel> model,
                            LandmarkDetector& detector, const PhotoReadSettings& settings) {
  return FaceEditor(read_photo(file, settings), std::move(model), detector);
}

void FaceEditor::score_faces(std::vector<DetectedFace> faces) {
  faces_.clear();
  contrast_.clear();
  for (DetectedFace& face : faces) {
    EditorFace f;
    if (model_) f.score = model_->score(detection_, face.landmarks);
    double contrast = 0;  // 0: no texture change for this face
    if (model_ && !model_->texture.empty()) {
      try {
        contrast = patch_contrast(mouth_patch(detection_, face.landmarks));
      } catch (const InvalidArgument&) {
        // no mouth crop (a mouth outside the photo): the face is edited by its geometry alone
      }
    }
    contrast_.push_back(contrast);
    f.skipped = edit_obstacle(detection_, face);
    f.detected = std::move(face);
    faces_.push_back(std::move(f));
  }
  forget_gains();
}

// A gain below 1 (the face over-reacts) scales the texture down with the geometry.
double FaceEditor::texture_change(double delta, double gain) { return delta * std::min(1.0, gain); }

void FaceEditor::add_texture(cv::Mat& image, int face, const Landmarks& moved, double delta, const cv::Rect& region) const {
  const double contrast = contrast_[static_cast<std::size_t>(face)];
  if (contrast <= 0 || delta == 0.0 || texture_weight_ <= 0) return;
  try {
    model_->texture.apply(image, moved, texture_weight_ * delta, contrast, region);
  } catch (const InvalidArgument&) {
    // the moved landmarks give no crop (degenerate): leave the warp as it is
  }
}

void FaceEditor::forget_gains() {
  cache_->nodes.assign(faces_.size(), {});
  cache_->reached.assign(faces_.size(), {});
  cache_->strengths.assign(faces_.size(), {});
}

void FaceEditor::set_warp_settings(const FlowWarpSettings& settings) {
  warp_settings_ = settings;
  forget_gains();
}

void FaceEditor::set_max_shift(double eye_distances) {
  max_shift_ = eye_distances;
  forget_gains();
}

void FaceEditor::set_texture_weight(double weight) {
  texture_weight_ = weight;
  forget_gains();
}

void FaceEditor::set_calibration(const EditCalibration& calibration) {
  calibration_ = calibration;
  std::sort(calibration_.nodes.begin(), calibration_.nodes.end());
  calibration_.nodes.erase(std::remove(calibration_.nodes.begin(), calibration_.nodes.end(), 0.0),
                           calibration_.nodes.end());
  forget_gains();
}

Landmarks FaceEditor::scaled_landmarks(int face, double delta, double gain) const {
  if (!model_) throw std::logic_error("FaceEditor: no face model, so no strength edit");
  if (face < 0 || face >= face_count()) throw std::out_of_range("FaceEditor: no face " + std::to_string(face));
  const EditorFace& f = faces_[static_cast<std::size_t>(face)];
  const Landmarks& detected = f.detected.landmarks;
  Landmarks moved = model_->moved_landmarks(detected, f.score, delta);
  // Before the bound: the constraint is the same at any gain, and the shift it takes away
  // (mostly the corners moving in) is left to the rest of the change.
  if (delta < 0) keep_mouth_from_rounding(detected, moved);
  double factor = gain;
  if (max_shift_ > 0) {
    double largest = 0;
    for (int i = 0; i < kLandmarkCount; ++i) largest = std::max(largest, gain * cv::norm(moved[i] - detected[i]));
    const double bound = max_shift_ * face_frame(detected).scale;
    if (largest > 0) factor = gain * bound * std::tanh(largest / bound) / largest;
  }
  for (int i = 0; i < kLandmarkCount; ++i) moved[i] = detected[i] + (moved[i] - detected[i]) * static_cast<float>(factor);
  keep_eyes_open(detected, moved);
  keep_lips_apart(detected, moved);
  if (delta > 0) keep_closed_mouth_closed(detected, moved);
  return moved;
}

Landmarks FaceEditor::moved_landmarks(int face, double delta) const {
  if (delta == 0.0) return scaled_landmarks(face, 0.0, 1.0);
  return scaled_landmarks(face, delta, gain(face, delta));
}

double FaceEditor::verified_change(int face, const Landmarks& moved, double texture_change, bool redetect) const {
  if (!verifier_) throw std::logic_error("FaceEditor: no landmark detector to verify the edit with");
  if (!model_) throw std::logic_error("FaceEditor: no face model to score the edit with");
  const EditedCrop edited = edited_crop(face, moved, texture_change);
  const cv::Rect& box = faces_.at(static_cast<std::size_t>(face)).detected.box;
  return change_in(face, edited, redetect ? redetected_box(face, edited) : box);
}

bool FaceEditor::edits(int face) const {
  if (face < 0 || face >= face_count()) throw std::out_of_range("FaceEditor: no face " + std::to_string(face));
  return force_ || faces_[static_cast<std::size_t>(face)].skipped.empty();
}

std::optional<double> FaceEditor::reached_strength(int face, double delta, bool redetect) const {
  if (face < 0 || face >= face_count()) throw std::out_of_range("FaceEditor: no face " + std::to_string(face));
  if (!verifier_ || !model_) return std::nullopt;
  const double before = faces_[static_cast<std::size_t>(face)].score.strength;
  if (delta == 0.0 || !edits(face)) return before;
  const std::pair<double, bool> key(delta, redetect);
  {
    std::lock_guard<std::mutex> lock(cache_->mutex);
    const auto& strengths = cache_->strengths[static_cast<std::size_t>(face)];
    if (const auto it = strengths.find(key); it != strengths.end()) return it->second;
    // A calibrated node's own check, when it fitted in the face's box (re-detection there
    // recalibrates only when the box moved, so a node that re-detects is measured again).
    if (!redetect && calibration_.enabled && !redetects(delta)) {
      const auto& nodes = cache_->nodes[static_cast<std::size_t>(face)];
      if (const auto it = nodes.find(delta); it != nodes.end()) return before + it->second.change;
    }
  }
  const double g = gain(face, delta);  // outside the lock: it may calibrate
  std::optional<double> reached;
  try {
    reached = before + verified_change(face, scaled_landmarks(face, delta, g), texture_change(delta, g), redetect);
  } catch (const InvalidArgument&) {
    // the re-fit has no eyes apart or no mouth to crop: nothing the model can score
  }
  std::lock_guard<std::mutex> lock(cache_->mutex);
  cache_->strengths[static_cast<std::size_t>(face)][key] = reached;
  return reached;
}

FaceEditor::EditedCrop FaceEditor::edited_crop(int face, const Landmarks& moved, double texture_change) const {
  const EditorFace& f = faces_.at(static_cast<std::size_t>(face));
  const cv::Rect bounds(0, 0, detection_.cols, detection_.rows);
  FaceWarp warp = landmark_warp(f.detected.landmarks, moved, detection_.size());
  // Only the neighbourhood of the face is warped, re-fitted and scored (the score is the
  // same for shifted landmarks and pixels).
  EditedCrop edited;
  edited.crop = (warp.region | fit_neighbourhood(f.detected.box)) & bounds;
  const cv::Point2f origin(static_cast<float>(edited.crop.x), static_cast<float>(edited.crop.y));
  warp.region -= edited.crop.tl();
  for (auto* points : {&warp.source, &warp.target})
    for (cv::Point2f& p : *points) p -= origin;
  const cv::Mat before = detection_(edited.crop);
  edited.pixels = before.clone();
  warp_faces_into(before, {warp}, warp_settings_, edited.pixels);
  Landmarks shifted = moved;
  for (cv::Point2f& p : shifted) p -= origin;
  add_texture(edited.pixels, face, shifted, texture_change, warp.region);
  return edited;
}

cv::Mat FaceEditor::edited_grey(const EditedCrop& edited) const {
  std::call_once(cache_->grey_once, [this] { cache_->grey = landmark_grey(detection_).clone(); });
  cv::Mat whole = cache_->grey.clone();
  landmark_grey(edited.pixels).copyTo(whole(edited.crop));
  return whole;
}

cv::Rect FaceEditor::redetected_box(int face, const EditedCrop& edited) const {
  const cv::Rect& box = faces_.at(static_cast<std::size_t>(face)).detected.box;
  const cv::Mat whole = edited_grey(edited);  // the whole photo: the HOG pyramid depends on its size
  LandmarkDetector detector = take_detector();
  const std::vector<cv::Rect> found = detector.boxes_nearby(whole, box);
  give_back(std::move(detector));
  const cv::Rect* again = overlapping_box(found, box);
  return again ? *again : box;
}

double FaceEditor::change_in(int face, const EditedCrop& edited, const cv::Rect& box) const {
  const EditorFace& f = faces_.at(static_cast<std::size_t>(face));
  Landmarks fitted;
  if (box == f.detected.box) {
    fitted = verifier_->fit(edited.pixels, box - edited.crop.tl());
  } else {  // another box may read pixels beyond the crop: fitted on the whole photo
    fitted = verifier_->fit(edited_grey(edited), box);
    const cv::Point2f origin(static_cast<float>(edited.crop.x), static_cast<float>(edited.crop.y));
    for (cv::Point2f& p : fitted) p -= origin;
  }
  return model_->score(edited.pixels, fitted).strength - f.score.strength;
}

LandmarkDetector FaceEditor::take_detector() const {
  std::lock_guard<std::mutex> lock(cache_->mutex);
  if (cache_->detectors.empty()) return *verifier_;
  LandmarkDetector d = std::move(cache_->detectors.back());
  cache_->detectors.pop_back();
  return d;
}

void FaceEditor::give_back(LandmarkDetector detector) const {
  std::lock_guard<std::mutex> lock(cache_->mutex);
  cache_->detectors.push_back(std::move(detector));
}

bool FaceEditor::redetects(double node) const {
  const double from = node < 0 ? calibration_.redetect_from_less_happy : calibration_.redetect_from;
  return from > 0 && std::abs(node) >= from;
}

// The re-fitted change is a jumpy, roughly linear function of the gain (the predictor's
// regression trees respond in steps): from first_gain, fit achieved = k * g by least
// squares through the origin (an unwarped face re-fits to itself) over the gains tried so
// far, try delta / k next, and keep the tried gain whose verified change came closest:
// what the editor returns is always a gain it has checked. A face that falls short even
// at max_gain tries halved gains next (its change often peaks below max_gain), up to
// max_steps re-fits.
FaceEditor::Calibrated FaceEditor::calibrate(int face, double delta, double target, double ceiling) const {
  EditedCrop edited;  // the edit at the gain kept
  Calibrated c = calibrate_with(face, delta, target, ceiling, false, &edited);
  if (!redetects(delta) || edited.pixels.empty()) return c;
  // The final check with the HOG detector run again: a moved HOG box re-fits the edit
  // differently (the same box re-fits it exactly as the calibration saw).
  const cv::Rect& box = faces_[static_cast<std::size_t>(face)].detected.box;
  cv::Rect found = box;
  try {
    found = redetected_box(face, edited);
  } catch (const std::exception&) {
    return c;  // degenerate: keep what the box re-fit saw
  }
  return found == box ? c : calibrate_with(face, delta, target, ceiling, true);
}

FaceEditor::Calibrated FaceEditor::calibrate_with(int face, double delta, double target, double ceiling,
                                                  bool redetect, EditedCrop* kept) const {
  const double max_gain = delta < 0 ? calibration_.max_gain_less_happy : calibration_.max_gain;
  double g = std::clamp(calibration_.first_gain, 0.25, max_gain);
  Calibrated best{g, 0.0};
  double best_error = std::numeric_limits<double>::infinity();
  bool best_acceptable = false;
  // Tries the gain g; false when the re-fit came out degenerate (no eyes apart, no mouth to
  // crop: warp no further). An acceptable change (the sign of target, below the ceiling)
  // beats any other, then the closest wins.
  double a = 0;
  const cv::Rect& box = faces_[static_cast<std::size_t>(face)].detected.box;
  const auto try_gain = [&] {
    EditedCrop edited;
    try {
      edited = edited_crop(face, scaled_landmarks(face, delta, g), texture_change(delta, g));
      a = change_in(face, edited, redetect ? redetected_box(face, edited) : box);
    } catch (const std::exception&) {
      return false;
    }
    const double error = std::abs(a - target);
    const bool acceptable = a * target > 0 && std::abs(a) < ceiling;
    if (acceptable > best_acceptable || (acceptable == best_acceptable && error < best_error)) {
      best_error = error, best = {g, a}, best_acceptable = acceptable;
      if (kept) *kept = std::move(edited);
    }
    return true;
  };
  double sum_ag = 0, sum_gg = 0, lowest = g;
  bool halving = false;
  for (int step = 0; step < std::max(calibration_.max_steps, 1); ++step) {
    if (!try_gain()) return best;
    if (best_acceptable && best_error <= calibration_.tolerance * std::abs(target)) return best;
    sum_ag += a * g;
    sum_gg += g * g;
    const double slope = sum_ag / sum_gg;
    // A slope of the wrong sign or tiny: the face barely responds; try more displacement.
    double next = std::clamp(slope * target > 0 ? target / slope : 2.0 * g, 0.25, max_gain);
    // The same gain again (short even at max_gain): the re-fitted change often falls again
    // at large gains (the predictor loses the mouth), so try half the smallest gain tried,
    // and halve on only while that came closer.
    lowest = std::min(lowest, g);
    if (halving && best.gain != g) break;  // the last halving did not come closer
    halving = std::abs(next - g) < 0.02 || halving;
    if (halving) next = 0.5 * lowest;
    if (next < 0.25) break;
    g = next;
  }
  // Nothing acceptable (every change of the wrong sign, or beyond what the face reaches
  // at the outer node): smaller warps, which such faces often see the right way.
  lowest = std::min(lowest, g);
  for (int extra = 0; extra < calibration_.extra_steps && !best_acceptable; ++extra) {
    g = 0.5 * lowest;
    if (g < 0.05 || !try_gain()) break;
    lowest = g;
  }
  return best;
}

FaceEditor::Calibrated FaceEditor::node_result(int face, double node) const {
  {
    std::lock_guard<std::mutex> lock(cache_->mutex);
    const auto& nodes = cache_->nodes.at(static_cast<std::size_t>(face));
    if (const auto it = nodes.find(node); it != nodes.end()) return it->second;
  }
  // A node inside the reach node aims below what the face reaches there, so a face that
  // cannot reach the reach node still changes more for a larger request (monotone)
  // instead of reaching its limit already at the inner nodes.
  double target = node, ceiling = std::numeric_limits<double>::infinity();
  const double reach_node = calibration_.reach_node;
  if (reach_node > 0 && std::abs(node) < reach_node) {
    const double reached = reach(face, node > 0 ? reach_node : -reach_node);
    if (reached * node > 0 && std::abs(reached) < reach_node) {
      target = std::copysign(std::min(std::abs(node), std::abs(reached) * std::sqrt(std::abs(node) / reach_node)), node);
      ceiling = std::abs(reached);
    }
  }
  // Calibrated outside the lock (other faces and nodes go on); two threads asking for the
  // same node compute the same result.
  const Calibrated c = calibrate(face, node, target, ceiling);
  std::lock_guard<std::mutex> lock(cache_->mutex);
  cache_->nodes[static_cast<std::size_t>(face)][node] = c;
  return c;
}

double FaceEditor::node_gain(int face, double node) const { return node_result(face, node).gain; }

double FaceEditor::reach(int face, double node) const {
  {
    std::lock_guard<std::mutex> lock(cache_->mutex);
    const auto& reached = cache_->reached.at(static_cast<std::size_t>(face));
    if (const auto it = reached.find(node); it != reached.end()) return it->second;
  }
  // One re-fit at the first gain: a lower bound of what the node's own calibration reaches
  // when the face falls short there (it keeps the closest gain tried, this one included).
  // Never the node's calibration itself, even when cached: the inner nodes' gains must not
  // depend on which node a slider visited first. Re-detected as the node's own check is
  // (redetect_from): a box re-fit's reach that the re-detected box does not see let the
  // inner nodes aim beyond what the outer one ends at.
  const double g = std::clamp(calibration_.first_gain, 0.25, calibration_.max_gain);
  double change = 0.0;
  try {
    change = verified_change(face, scaled_landmarks(face, node, g), texture_change(node, g), redetects(node));
  } catch (const std::exception&) {
    // degenerate re-fit: no reach known, the inner nodes aim at themselves
  }
  std::lock_guard<std::mutex> lock(cache_->mutex);
  cache_->reached[static_cast<std::size_t>(face)][node] = change;
  return change;
}

double FaceEditor::gain(int face, double delta) const {
  if (face < 0 || face >= face_count()) throw std::out_of_range("FaceEditor: no face " + std::to_string(face));
  if (!calibration_.enabled || !verifier_ || !model_ || delta == 0.0) return 1.0;
  // The nodes on delta's side of zero, innermost first.
  std::vector<double> side;
  for (double n : calibration_.nodes)
    if (n * delta > 0) side.push_back(n);
  if (delta < 0) std::reverse(side.begin(), side.end());
  if (side.empty()) return node_gain(face, delta);  // no nodes: every change calibrated exactly
  const double magnitude = std::abs(delta);
  if (magnitude <= std::abs(side.front())) return node_gain(face, side.front());
  for (std::size_t k = 1; k < side.size(); ++k) {
    const double inner = std::abs(side[k - 1]), outer = std::abs(side[k]);
    if (magnitude <= outer) {
      if (magnitude == outer) return node_gain(face, side[k]);
      const double t = (magnitude - inner) / (outer - inner);
      return (1 - t) * node_gain(face, side[k - 1]) + t * node_gain(face, side[k]);
    }
  }
  return node_gain(face, side.back());
}

cv::Mat FaceEditor::render(double delta) const {
  return render(std::vector<double>(faces_.size(), delta));
}

namespace {
std::vector<FaceWarp> face_warps(const std::vector<EditorFace>& faces, const std::vector<Landmarks>& moved,
                                 cv::Size image_size) {
  if (moved.size() != faces.size()) throw InvalidArgument("FaceEditor: one landmark set per face needed");
  std::vector<FaceWarp> warps;
  for (std::size_t i = 0; i < faces.size(); ++i)
    warps.push_back(landmark_warp(faces[i].detected.landmarks, moved[i], image_size));
  return warps;
}
}  // namespace

std::vector<Landmarks> FaceEditor::all_moved_landmarks(const std::vector<double>& deltas) const {
  if (deltas.size() != faces_.size())
    throw InvalidArgument("FaceEditor::render: " + std::to_string(deltas.size()) +
                                " changes for " + std::to_string(faces_.size()) + " faces");
  std::vector<Landmarks> moved(faces_.size());
  for (std::size_t i = 0; i < faces_.size(); ++i)
    moved[i] = deltas[i] == 0.0 || !edits(static_cast<int>(i)) ? faces_[i].detected.landmarks
                                                               : moved_landmarks(static_cast<int>(i), deltas[i]);
  return moved;
}

cv::Mat FaceEditor::render(const std::vector<double>& deltas) const {
  cv::Mat output;
  render_into(deltas, output);
  return output;
}

cv::Mat FaceEditor::render_landmarks(const std::vector<Landmarks>& moved) const {
  return warp_faces(photo_.pixels, face_warps(faces_, moved, photo_.pixels.size()), warp_settings_);
}

void FaceEditor::render_into(const std::vector<double>& deltas, cv::Mat& output) const {
  const std::vector<Landmarks> moved = all_moved_landmarks(deltas);
  const std::vector<FaceWarp> warps = face_warps(faces_, moved, photo_.pixels.size());
  if (output.size() != photo_.pixels.size() || output.type() != photo_.pixels.type() || output.data == photo_.pixels.data)
    output = photo_.pixels.clone();
  warp_faces_into(photo_.pixels, warps, warp_settings_, output);
  for (std::size_t i = 0; i < warps.size(); ++i)
    if (deltas[i] != 0.0 && edits(static_cast<int>(i)))
      add_texture(output, static_cast<int>(i), moved[i], texture_change(deltas[i], gain(static_cast<int>(i), deltas[i])),
                  warps[i].region & cv::Rect(cv::Point(), output.size()));
}

Photo FaceEditor::edited_photo(const std::vector<double>& deltas) const {
  Photo edited = photo_;  // metadata, orientation and JPEG source: a JPEG keeps its coding
  edited.pixels = render(deltas);
  return edited;
}

}  // namespace emotune
