#pragma once
// FaceEditor (DESIGN.md "FaceEditor"): one photo, decoded once, its faces detected and
// scored once; a new slider value only recomputes the moved landmarks and the warp.
//
// Thread safety: construction does the slow work (decode, detect, score). After that,
// every const member may be called from many threads at once (a GUI thread pool rendering
// previews, say): they read the cached state and return fresh images. The FaceModel is
// shared read-only. Non-const members (the setters) must not race with renders.
#include <filesystem>
#include <memory>
#include <vector>

#include "emotune/face/face_model.h"
#include "emotune/face/flow_warp.h"
#include "emotune/face/landmark_detector.h"
#include "emotune/face/photo_io.h"

namespace emotune {

// The warp that takes a face from `detected` to `moved` landmarks: the inner points move
// (iBUG 17-67 without the inner mouth corners 60 and 64, which would pin the mouth
// corners 48 and 54 a few pixels away), the jaw points 0-16 stay, inside
// face_warp_region(all 68 points) clipped to `image_size`.
FaceWarp landmark_warp(const Landmarks& detected, const Landmarks& moved, cv::Size image_size);

// An 8-bit copy of `image` the landmark detector accepts (16-bit scaled by 1/257).
cv::Mat detection_image(const cv::Mat& image);

struct EditorFace {
  DetectedFace detected;  // box and landmarks found in the photo
  FaceScore score;        // cluster and strength before any edit
};

class FaceEditor {
 public:
  // Detects every face of `photo` with `detector` (not thread safe: one per thread) and
  // scores each with `model`. A photo without a face is valid: it has face_count() == 0
  // and renders unchanged. With a null model the faces are not scored and only
  // render_landmarks works (moved_landmarks/render throw std::logic_error).
  FaceEditor(Photo photo, std::shared_ptr<const FaceModel> model, LandmarkDetector& detector);
  // With faces found elsewhere (a landmark cache, another detector run): scores them.
  FaceEditor(Photo photo, std::shared_ptr<const FaceModel> model, std::vector<DetectedFace> faces);
  // Reads `file` (read_photo, PhotoError on failure) and detects, as the first form.
  static FaceEditor open(const std::filesystem::path& file, std::shared_ptr<const FaceModel> model,
                         LandmarkDetector& detector, const PhotoReadSettings& settings = {});

  const Photo& photo() const { return photo_; }
  int face_count() const { return static_cast<int>(faces_.size()); }
  const std::vector<EditorFace>& faces() const { return faces_; }
  bool has_model() const { return model_ != nullptr; }

  // Face `face`'s landmarks for a strength change of `delta` (cluster standard deviations;
  // FaceModel::moved_landmarks), the change scaled down as a whole when a point would move
  // more than max_shift() eye distances. delta = 0 gives the detected landmarks.
  Landmarks moved_landmarks(int face, double delta) const;

  // The photo's pixels with every face changed by `delta`; delta = 0 returns them exactly.
  cv::Mat render(double delta) const;
  // One change per face (deltas.size() == face_count(), else std::invalid_argument).
  cv::Mat render(const std::vector<double>& deltas) const;
  // Each face warped from its detected landmarks to `moved` (one set per face): for
  // displacements that do not come from the model (tests, manual tools).
  cv::Mat render_landmarks(const std::vector<Landmarks>& moved) const;
  // render(deltas) into `output`, reusing its buffer: when `output` already has the
  // photo's size and type, only the face regions are rewritten, so everything else must
  // still hold the photo's pixels (as a previous render_into left it). Otherwise `output`
  // becomes a copy of the photo first. The fast path for a live slider on large photos.
  void render_into(const std::vector<double>& deltas, cv::Mat& output) const;
  // render(deltas) with the photo's metadata, ready for write_photo.
  Photo edited_photo(const std::vector<double>& deltas) const;

  const FlowWarpSettings& warp_settings() const { return warp_settings_; }
  void set_warp_settings(const FlowWarpSettings& settings) { warp_settings_ = settings; }
  // Far outside its training range a model can ask to move the mouth by half an eye
  // distance, which no warp makes look natural: larger changes are bounded to this
  // (in eye distances; default 0.15; <= 0: no bound).
  double max_shift() const { return max_shift_; }
  void set_max_shift(double eye_distances) { max_shift_ = eye_distances; }

 private:
  void score_faces(std::vector<DetectedFace> faces);
  std::vector<Landmarks> all_moved_landmarks(const std::vector<double>& deltas) const;

  Photo photo_;
  std::shared_ptr<const FaceModel> model_;
  std::vector<EditorFace> faces_;
  FlowWarpSettings warp_settings_;
  double max_shift_ = 0.15;
};

}  // namespace emotune
