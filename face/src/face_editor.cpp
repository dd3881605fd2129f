#include "emotune/face/face_editor.h"

#include <algorithm>
#include <stdexcept>
#include <utility>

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
    : photo_(std::move(photo)), model_(std::move(model)) {
  score_faces(detector.detect(detection_image(photo_.pixels)));
}

FaceEditor::FaceEditor(Photo photo, std::shared_ptr<const FaceModel> model, std::vector<DetectedFace> faces)
    : photo_(std::move(photo)), model_(std::move(model)) {
  score_faces(std::move(faces));
}

FaceEditor FaceEditor::open(const std::filesystem::path& file, std::shared_ptr<const FaceModel> model,
                            LandmarkDetector& detector, const PhotoReadSettings& settings) {
  return FaceEditor(read_photo(file, settings), std::move(model), detector);
}

void FaceEditor::score_faces(std::vector<DetectedFace> faces) {
  faces_.clear();
  const cv::Mat image = faces.empty() || !model_ ? cv::Mat() : detection_image(photo_.pixels);
  for (DetectedFace& face : faces) {
    EditorFace f;
    if (model_) f.score = model_->score(image, face.landmarks);
    f.detected = std::move(face);
    faces_.push_back(std::move(f));
  }
}

Landmarks FaceEditor::moved_landmarks(int face, double delta) const {
  if (!model_) throw std::logic_error("FaceEditor: no face model, so no strength edit");
  if (face < 0 || face >= face_count()) throw std::out_of_range("FaceEditor: no face " + std::to_string(face));
  const EditorFace& f = faces_[static_cast<std::size_t>(face)];
  const Landmarks& detected = f.detected.landmarks;
  Landmarks moved = model_->moved_landmarks(detected, f.score, delta);
  if (max_shift_ > 0) {
    double largest = 0;
    for (int i = 0; i < kLandmarkCount; ++i) largest = std::max(largest, cv::norm(moved[i] - detected[i]));
    const double bound = max_shift_ * face_frame(detected).scale;
    if (largest > bound) {
      const float keep = static_cast<float>(bound / largest);
      for (int i = 0; i < kLandmarkCount; ++i) moved[i] = detected[i] + (moved[i] - detected[i]) * keep;
    }
  }
  return moved;
}

cv::Mat FaceEditor::render(double delta) const {
  return render(std::vector<double>(faces_.size(), delta));
}

namespace {
std::vector<FaceWarp> face_warps(const std::vector<EditorFace>& faces, const std::vector<Landmarks>& moved,
                                 cv::Size image_size) {
  if (moved.size() != faces.size()) throw std::invalid_argument("FaceEditor: one landmark set per face needed");
  std::vector<FaceWarp> warps;
  for (std::size_t i = 0; i < faces.size(); ++i)
    warps.push_back(landmark_warp(faces[i].detected.landmarks, moved[i], image_size));
  return warps;
}
}  // namespace

std::vector<Landmarks> FaceEditor::all_moved_landmarks(const std::vector<double>& deltas) const {
  if (deltas.size() != faces_.size())
    throw std::invalid_argument("FaceEditor::render: " + std::to_string(deltas.size()) +
                                " changes for " + std::to_string(faces_.size()) + " faces");
  std::vector<Landmarks> moved(faces_.size());
  for (std::size_t i = 0; i < faces_.size(); ++i)
    moved[i] = deltas[i] == 0.0 ? faces_[i].detected.landmarks : moved_landmarks(static_cast<int>(i), deltas[i]);
  return moved;
}

cv::Mat FaceEditor::render(const std::vector<double>& deltas) const { return render_landmarks(all_moved_landmarks(deltas)); }

cv::Mat FaceEditor::render_landmarks(const std::vector<Landmarks>& moved) const {
  return warp_faces(photo_.pixels, face_warps(faces_, moved, photo_.pixels.size()), warp_settings_);
}

void FaceEditor::render_into(const std::vector<double>& deltas, cv::Mat& output) const {
  const std::vector<FaceWarp> warps = face_warps(faces_, all_moved_landmarks(deltas), photo_.pixels.size());
  if (output.size() != photo_.pixels.size() || output.type() != photo_.pixels.type() || output.data == photo_.pixels.data)
    output = photo_.pixels.clone();
  warp_faces_into(photo_.pixels, warps, warp_settings_, output);
}

Photo FaceEditor::edited_photo(const std::vector<double>& deltas) const {
  Photo edited;
  edited.pixels = render(deltas);
  edited.metadata = photo_.metadata;
  return edited;
}

}  // namespace emotune
