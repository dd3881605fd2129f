#pragma once
// FaceEditor (docs/editing.md "Using the library (GUI, tools)"): one photo, decoded once,
// its faces detected and scored once; a new slider value only recomputes the moved
// landmarks and the warp.
//
// The editor orchestrates: the model's landmark displacement, scaled per face by the gain
// of the closed loop (ClosedLoopCalibration, closed_loop_calibration.h) and kept plausible
// (landmark_plausibility.h), is warped and shaded into the photo.
//
// Thread safety: construction does the slow work (decode, detect, score). After that,
// every const member may be called from many threads at once (a GUI thread pool rendering
// previews, say): they read the cached state and return fresh images; gains are
// calibrated on first use (calibrate()) and cached under a lock. The FaceModel is shared
// read-only. Non-const members (the setters) must not race with renders. Movable, not
// copyable. The free functions below touch only their arguments and may be called from
// many threads at once.
#include <filesystem>
#include <map>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <vector>

#include "emotune/core/errors.h"
#include "emotune/face/closed_loop_calibration.h"
#include "emotune/face/face_model.h"
#include "emotune/face/flow_warp.h"
#include "emotune/face/landmark_detector.h"
#include "emotune/face/photo_io.h"

namespace emotune {

// The warp that takes a face from `detected` to `moved` landmarks: the inner points move
// (iBUG 17-67 without the inner mouth corners 60 and 64, which would pin the mouth
// corners 48 and 54 a few pixels away), the jaw points 0-16 stay, inside
// face_warp_region(all 68 points) clipped to `image_size`. In a mouth open by at least
// 0.1 eye distances (before and after) the middles of the inner lip columns move
// together, by their mean motion, so the teeth between them keep their size. Throws
// InvalidArgument as face_frame(detected) does (eyes that coincide, a non-finite point).
FaceWarp landmark_warp(const Landmarks& detected, const Landmarks& moved, cv::Size image_size);

// `image` at 8 bits, as the landmark detector accepts it: 8-bit images are returned as
// they are (sharing pixels), 16-bit ones scaled by 1/257, float ones (0..1) by 255.
cv::Mat detection_image(const cv::Mat& image);

struct EditorFace {
  DetectedFace detected;  // box and landmarks found in the photo
  FaceScore score;        // cluster and strength before any edit
  // Why the editor leaves this face as it is (edit_obstacle: too small, partial, mouth
  // covered); empty when it edits it. FaceEditor::set_force edits it anyway.
  std::string skipped;
};

class FaceEditor {
 public:
  // Detects every face of `photo` with `detector` (not thread safe: one per thread) and
  // scores each with `model`; a clone of `detector` verifies edits (closed loop). A photo
  // without a face is valid: it has face_count() == 0 and renders unchanged. With a null
  // model the faces are not scored and only render_landmarks works (moved_landmarks/render
  // throw std::logic_error). Throws what detector.detect and FaceModel::score throw
  // (InvalidArgument).
  FaceEditor(Photo photo, std::shared_ptr<const FaceModel> model, LandmarkDetector& detector);
  // With faces found elsewhere (a landmark cache, another detector run): scores them.
  // Without `verifier` there is nothing to close the loop with: edits are open loop.
  // Throws what FaceModel::score throws.
  FaceEditor(Photo photo, std::shared_ptr<const FaceModel> model, std::vector<DetectedFace> faces,
             std::optional<LandmarkDetector> verifier = std::nullopt);
  FaceEditor(FaceEditor&&) noexcept;
  FaceEditor& operator=(FaceEditor&&) noexcept;
  ~FaceEditor();
  // Reads `file` (read_photo, PhotoError on failure) and detects, as the first form.
  static FaceEditor open(const std::filesystem::path& file, std::shared_ptr<const FaceModel> model,
                         LandmarkDetector& detector, const PhotoReadSettings& settings = {});

  const Photo& photo() const { return photo_; }
  int face_count() const { return static_cast<int>(faces_.size()); }
  const std::vector<EditorFace>& faces() const { return faces_; }
  bool has_model() const { return model_ != nullptr; }

  // The landmarks the edit of face `face` by `delta` (cluster standard deviations) warps
  // to: the detected ones plus the model's displacement (FaceModel::moved_landmarks) times
  // calibrate(face, delta), for delta < 0 kept from rounding the mouth (keep_mouth_from_rounding),
  // bounded softly by max_shift(), eyes kept open (keep_eyes_open), inner lips uncrossed
  // (keep_lips_apart), for delta > 0 a closed mouth kept closed (keep_closed_mouth_closed):
  // the rules of landmark_plausibility.h.
  // delta = 0 gives the detected landmarks. Calibrates first (see calibrate()). Throws
  // std::logic_error without a model and std::out_of_range for a face that does not exist.
  Landmarks moved_landmarks(int face, double delta) const;
  // Calibrates the factor on the model's displacement for `delta` and returns it (1 when
  // calibration is off, there is no verifier or delta = 0): the first call for a node of
  // EditCalibration calibrates it (slow: a few warps and re-fits of the face,
  // ClosedLoopCalibration::calibrate); later calls read the cache. Thread safe like every
  // const member. Throws std::out_of_range for a face that does not exist.
  double calibrate(int face, double delta) const;
  // The strength change the landmark detector finds when face `face` alone is warped to
  // `moved` (and, with the model's MouthTexture, shaded for a strength change of
  // `texture_change`): the shape predictor re-fitted in the face's box on the edited 8-bit
  // pixels, scored with FaceModel::score, minus the face's score. With `redetect`, the
  // predictor fits in the box the HOG detector finds again on the edited photo around the
  // face (LandmarkDetector::detect_nearby, then overlapping_face of the face's box; the
  // face's box when it finds none). Needs a verifier and a model (std::logic_error
  // otherwise).
  double verified_change(int face, const Landmarks& moved, double texture_change = 0.0, bool redetect = false) const;
  bool can_verify() const;

  // What the edit of face `face` by `delta` reaches: the face's strength as the landmark
  // detector and the model see it in the edited photo, for a front end to show beside (or
  // instead of) the request score.strength + delta. The face alone is edited as render()
  // edits it (moved_landmarks(face, delta), the same texture change), the HOG detector is
  // run again around it (LandmarkDetector::boxes_nearby, the face's box when it finds none
  // there), the shape predictor fitted in that box and the result scored with
  // FaceModel::score: what `eval-edit` measures, face by face. delta = 0 gives
  // score.strength exactly.
  // Cost: calibrate(face, delta) first (the first visit of a calibration node calibrates
  // it); then one warp of the face's neighbourhood, one nearby HOG scan and one
  // predictor fit (the cost of one re-detected calibration step), cached per (face, delta):
  // cheap enough to call on every slider step.
  // std::nullopt when the editor cannot verify (no verifier or no model) or the re-fit on
  // the edited pixels is degenerate (no face to score). Throws std::out_of_range for a
  // face that does not exist. Thread safe like every const member.
  // With `redetect` false the predictor is fitted in the face's own box instead (the
  // calibration's check): free on a calibration node, whose calibration measured it
  // already, one warp and fit elsewhere; the batch engine reports that one.
  std::optional<double> reached_strength(int face, double delta, bool redetect = true) const;

  // The photo's pixels with every face that edits() changed by `delta`: warped to moved_landmarks and,
  // when the model has a MouthTexture, the lower face shaded for the strength change
  // texture_weight() * delta * min(1, calibrate(face, delta)) (MouthTexture::apply).
  // delta = 0 returns the pixels exactly. Calibrates first (see calibrate()).
  cv::Mat render(double delta) const;
  // One change per face (deltas.size() == face_count(), else InvalidArgument). Both forms
  // throw std::logic_error without a model when an edited face gets a non-zero change.
  cv::Mat render(const std::vector<double>& deltas) const;
  // Each face warped from its detected landmarks to `moved` (one set per face), geometry
  // only: for displacements that do not come from the model (tests, manual tools).
  // requires: moved.size() == face_count() (else InvalidArgument).
  cv::Mat render_landmarks(const std::vector<Landmarks>& moved) const;
  // render(deltas) into `output`, reusing its buffer: when `output` already has the
  // photo's size and type, only the face regions are rewritten, so everything else must
  // still hold the photo's pixels (as a previous render_into left it). Otherwise `output`
  // becomes a copy of the photo first. The fast path for a live slider on large photos.
  // `draft`: the warp resamples bilinearly instead of with warp_settings()' interpolation
  // (about twice as fast on a large face, a little softer): what a slider shows while it
  // is dragged, before the render the photo is saved with.
  void render_into(const std::vector<double>& deltas, cv::Mat& output, bool draft = false) const;
  // render(deltas) with the rest of photo() (metadata, orientation, JPEG source), ready for
  // write_photo.
  Photo edited_photo(const std::vector<double>& deltas) const;

  const FlowWarpSettings& warp_settings() const { return warp_settings_; }
  void set_warp_settings(const FlowWarpSettings& settings);  // forgets the calibrated gains
  // Far outside its training range a model can ask to move the mouth by half an eye
  // distance, which no warp makes look natural: the largest point shift s (in eye
  // distances) becomes max_shift * tanh(s / max_shift), the whole change scaled alike.
  // Smooth and increasing, so a larger delta always moves more (default 0.25; <= 0: no bound).
  double max_shift() const { return max_shift_; }
  void set_max_shift(double eye_distances);  // forgets the calibrated gains

  // The model's texture change is applied for texture_weight() * delta (0: geometry only).
  double texture_weight() const { return texture_weight_; }
  void set_texture_weight(double weight);  // forgets the calibrated gains

  // Whether render() edits face `face`: its `skipped` reason is empty, or force() is on.
  // A face not edited renders as it is for every change, and reaches its own strength.
  // Throws std::out_of_range for a face that does not exist.
  bool edits(int face) const;
  bool force() const { return force_; }
  void set_force(bool force) { force_ = force; }  // edit the skipped faces too

  const EditCalibration& calibration() const;
  // Forgets every calibrated gain.
  void set_calibration(const EditCalibration& calibration);

 private:
  // reached_strength's measurements, per face: (delta, redetect) -> the strength reached.
  struct ReachedCache {
    std::mutex mutex;
    std::vector<std::map<std::pair<double, bool>, std::optional<double>>> strengths;
  };
  // Face `face` alone warped to `moved` and shaded, in its neighbourhood of detection_.
  EditedCrop edited_crop(int face, const Landmarks& moved, double texture_change) const;
  void score_faces(std::vector<DetectedFace> faces);
  void forget_gains();  // the calibrated gains depend on the faces and every setting
  std::vector<Landmarks> all_moved_landmarks(const std::vector<double>& deltas) const;
  Landmarks scaled_landmarks(int face, double delta, double gain) const;
  // The strength change the texture is applied for, for a change `delta` at `gain`.
  static double texture_change(double delta, double gain);
  // The model's texture change for `delta` on face `face` warped to `moved`, inside `region`.
  void add_texture(cv::Mat& image, int face, const Landmarks& moved, double delta, const cv::Rect& region) const;

  Photo photo_;
  std::shared_ptr<const FaceModel> model_;
  std::vector<EditorFace> faces_;
  cv::Mat detection_;  // detection_image(photo_.pixels): what the verifier fits and scores
  std::vector<double> contrast_;  // per face: its mouth crop's grey spread (0: no texture change)
  FlowWarpSettings warp_settings_;
  double max_shift_ = 0.25;
  double texture_weight_ = 1.0;
  bool force_ = false;
  std::unique_ptr<ClosedLoopCalibration> loop_;  // held apart: it is not movable
  std::unique_ptr<ReachedCache> reached_;
};

}  // namespace emotune
