#include "emotune/face/face_editor.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <utility>

#include "emotune/face/edit_obstacle.h"
#include "emotune/face/face_features.h"
#include "emotune/face/ibug68.h"
#include "emotune/face/landmark_plausibility.h"
#include "emotune/face/mouth_appearance.h"

namespace emotune {

namespace {

// Teeth are rigid: the middle of each inner lip column open by at least this many eye
// distances, before and after the edit, is held to the open columns' mean motion, so the
// lips slide over the teeth instead of stretching them with the mouth. A narrower opening
// shows no teeth worth keeping, and an anchor there would sit on the lips.
constexpr double kTeethOpening = 0.10;

// A less happy change of 3 or more lifts this much of the smile folds' depth, a smaller
// one in proportion (relax_smile_folds): the sample photo's folds, which a narrowed mouth
// bends into kinks at D = -3, soften. 0.8 looked best there but cost eval-edit's seed 2
// monotonicity (95.2 -> 94.5 %); 0.5 raised it on all three splits (docs/EVALUATION.md).
constexpr double kFoldRelaxation = 0.5;

void add_teeth_anchors(const Landmarks& detected, const Landmarks& moved, FaceWarp& warp) {
  const double eye_distance = face_frame(detected).scale;
  std::vector<cv::Point2f> middles, motions;
  for (const ibug68::FacingPair pair : ibug68::kInnerLipPairs) {
    const auto upper = static_cast<std::size_t>(pair.upper), lower = static_cast<std::size_t>(pair.lower);
    const double opening = std::min(cv::norm(detected[upper] - detected[lower]), cv::norm(moved[upper] - moved[lower]));
    if (!(opening >= kTeethOpening * eye_distance)) continue;
    middles.push_back(0.5f * (detected[upper] + detected[lower]));
    motions.push_back(0.5f * (moved[upper] + moved[lower]) - middles.back());
  }
  if (middles.size() < 2) return;  // one anchor keeps no width
  cv::Point2f mean_motion(0.f, 0.f);
  for (const cv::Point2f& m : motions) mean_motion += m;
  mean_motion /= static_cast<float>(motions.size());
  for (const cv::Point2f& middle : middles) {
    warp.source.push_back(middle);
    warp.target.push_back(middle + mean_motion);
  }
}

}  // namespace

FaceWarp landmark_warp(const Landmarks& detected, const Landmarks& moved, cv::Size image_size) {
  FaceWarp warp;
  warp.region = face_warp_region(std::vector<cv::Point2f>(detected.begin(), detected.end()), image_size);
  for (int i = 0; i < kLandmarkCount; ++i) {
    if (i == ibug68::kRightInnerMouthCorner || i == ibug68::kLeftInnerMouthCorner) continue;
    warp.source.push_back(detected[static_cast<std::size_t>(i)]);
    warp.target.push_back(ibug68::kJaw.contains(i) ? detected[static_cast<std::size_t>(i)] : moved[static_cast<std::size_t>(i)]);
  }
  add_teeth_anchors(detected, moved, warp);
  return warp;
}

cv::Mat detection_image(const cv::Mat& image) {
  if (image.depth() == CV_8U) return image;
  cv::Mat eight_bit;
  image.convertTo(eight_bit, CV_8U, image.depth() == CV_16U ? 1.0 / 257.0 : 255.0);
  return eight_bit;
}

FaceEditor::FaceEditor(Photo photo, std::shared_ptr<const FaceModel> model, LandmarkDetector& detector)
    : photo_(std::move(photo)), model_(std::move(model)), detection_(detection_image(photo_.pixels)),
      loop_(std::make_unique<ClosedLoopCalibration>(detection_, model_, detector)),
      reached_(std::make_unique<ReachedCache>()) {
  score_faces(detector.detect(detection_));
}

FaceEditor::FaceEditor(Photo photo, std::shared_ptr<const FaceModel> model, std::vector<DetectedFace> faces,
                       std::optional<LandmarkDetector> verifier)
    : photo_(std::move(photo)), model_(std::move(model)), detection_(detection_image(photo_.pixels)),
      loop_(std::make_unique<ClosedLoopCalibration>(detection_, model_, std::move(verifier))),
      reached_(std::make_unique<ReachedCache>()) {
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
  std::vector<ClosedLoopCalibration::Face> calibrated;
  for (const EditorFace& f : faces_) calibrated.push_back({f.detected.box, f.score.strength});
  loop_->set_faces(std::move(calibrated));
  reached_->strengths.assign(faces_.size(), {});
}

// A gain below 1 (the face over-reacts) scales the texture down with the geometry.
double FaceEditor::texture_change(double delta, double gain) { return delta * std::min(1.0, gain); }

void FaceEditor::add_texture(cv::Mat& image, int face, const Landmarks& moved, double delta, const cv::Rect& region) const {
  const double contrast = contrast_[static_cast<std::size_t>(face)];
  if (contrast <= 0 || delta == 0.0 || texture_weight_ <= 0) return;
  try {
    model_->texture.apply(image, moved, texture_weight_ * delta, contrast, region);
    if (delta < 0) relax_smile_folds(image, moved, kFoldRelaxation * std::min(1.0, -delta / 3), region);
  } catch (const InvalidArgument&) {
    // the moved landmarks give no crop (degenerate): leave the warp as it is
  }
}

void FaceEditor::forget_gains() {
  loop_->forget();
  reached_->strengths.assign(faces_.size(), {});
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
  loop_->set_settings(calibration);
  reached_->strengths.assign(faces_.size(), {});
}

bool FaceEditor::can_verify() const { return loop_->has_verifier(); }

const EditCalibration& FaceEditor::calibration() const { return loop_->settings(); }

double FaceEditor::calibrate(int face, double delta) const {
  return loop_->calibrate(face, delta, [this](int f, double d, double g) {
    return edited_crop(f, scaled_landmarks(f, d, g), texture_change(d, g));
  });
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
  return scaled_landmarks(face, delta, calibrate(face, delta));
}

double FaceEditor::verified_change(int face, const Landmarks& moved, double texture_change, bool redetect) const {
  if (!loop_->has_verifier()) throw std::logic_error("FaceEditor: no landmark detector to verify the edit with");
  if (!model_) throw std::logic_error("FaceEditor: no face model to score the edit with");
  return loop_->verified_change(face, edited_crop(face, moved, texture_change), redetect);
}

bool FaceEditor::edits(int face) const {
  if (face < 0 || face >= face_count()) throw std::out_of_range("FaceEditor: no face " + std::to_string(face));
  return force_ || faces_[static_cast<std::size_t>(face)].skipped.empty();
}

std::optional<double> FaceEditor::reached_strength(int face, double delta, bool redetect) const {
  if (face < 0 || face >= face_count()) throw std::out_of_range("FaceEditor: no face " + std::to_string(face));
  if (!loop_->has_verifier() || !model_) return std::nullopt;
  const double before = faces_[static_cast<std::size_t>(face)].score.strength;
  if (delta == 0.0 || !edits(face)) return before;
  const std::pair<double, bool> key(delta, redetect);
  {
    std::lock_guard<std::mutex> lock(reached_->mutex);
    const auto& strengths = reached_->strengths[static_cast<std::size_t>(face)];
    if (const auto it = strengths.find(key); it != strengths.end()) return it->second;
  }
  // A calibrated node's own check, when it fitted in the face's box (a node whose HOG
  // re-detection moved the box was calibrated in the box found, so it is measured again).
  if (!redetect)
    if (const std::optional<double> change = loop_->calibrated_change(face, delta)) return before + *change;
  const double g = calibrate(face, delta);  // outside the lock: it may calibrate
  std::optional<double> reached;
  try {
    reached = before + verified_change(face, scaled_landmarks(face, delta, g), texture_change(delta, g), redetect);
  } catch (const InvalidArgument&) {
    // the re-fit has no eyes apart or no mouth to crop: nothing the model can score
  }
  std::lock_guard<std::mutex> lock(reached_->mutex);
  reached_->strengths[static_cast<std::size_t>(face)][key] = reached;
  return reached;
}

EditedCrop FaceEditor::edited_crop(int face, const Landmarks& moved, double texture_change) const {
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

void FaceEditor::render_into(const std::vector<double>& deltas, cv::Mat& output, bool draft) const {
  const std::vector<Landmarks> moved = all_moved_landmarks(deltas);
  const std::vector<FaceWarp> warps = face_warps(faces_, moved, photo_.pixels.size());
  if (output.size() != photo_.pixels.size() || output.type() != photo_.pixels.type() || output.data == photo_.pixels.data)
    output = photo_.pixels.clone();
  FlowWarpSettings settings = warp_settings_;
  if (draft) settings.interpolation = cv::INTER_LINEAR;
  warp_faces_into(photo_.pixels, warps, settings, output);
  for (std::size_t i = 0; i < warps.size(); ++i)
    if (deltas[i] != 0.0 && edits(static_cast<int>(i)))
      add_texture(output, static_cast<int>(i), moved[i], texture_change(deltas[i], calibrate(static_cast<int>(i), deltas[i])),
                  warps[i].region & cv::Rect(cv::Point(), output.size()));
}

Photo FaceEditor::edited_photo(const std::vector<double>& deltas) const {
  Photo edited = photo_;  // metadata, orientation and JPEG source: a JPEG keeps its coding
  edited.pixels = render(deltas);
  return edited;
}

}  // namespace emotune
