#pragma once
// FaceEditor (DESIGN.md "FaceEditor"): one photo, decoded once, its faces detected and
// scored once; a new slider value only recomputes the moved landmarks and the warp.
//
// Closed loop (docs/editing.md "Closed loop"): the model's landmark displacement is
// scaled per face by a gain chosen so that the landmark detector, run again on the warped
// pixels (its shape predictor, in the face's box), and FaceModel::score on them see the
// requested change. dlib's predictor sees only about half of a warp's shift (its shape
// prior pulls towards the mean), so the open-loop edit falls short by about half.
//
// Thread safety: construction does the slow work (decode, detect, score). After that,
// every const member may be called from many threads at once (a GUI thread pool rendering
// previews, say): they read the cached state and return fresh images; gains are
// calibrated on first use and cached under a lock. The FaceModel is shared read-only.
// Non-const members (the setters) must not race with renders.
#include <filesystem>
#include <map>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <vector>

#include "emotune/core/errors.h"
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
  // Why the editor leaves this face as it is (edit_obstacle: too small, partial, mouth
  // covered); empty when it edits it. FaceEditor::set_force edits it anyway.
  std::string skipped;
};

// How the closed loop picks a face's gain for a change `delta`. Deltas on `nodes` are
// calibrated exactly (a few re-fits, each a warp of the face's neighbourhood, the shape
// predictor in its box and a re-score; docs/editing.md "Closed loop"); between nodes the gain is interpolated linearly, beyond the outer nodes the
// outer gain is kept, so a slider calibrates each node once and then only interpolates.
struct EditCalibration {
  bool enabled = true;      // false: open loop (gain 1, the model's displacement as it is)
  double tolerance = 0.1;   // stop when a gain's |achieved - delta| <= tolerance * |delta|
  int max_steps = 4;        // re-fits per node at most
  double max_gain = 2.0;    // the largest factor on the model's displacement for delta > 0 (more looks wrong)
  // The same for less happy changes (delta < 0): keep_mouth_from_rounding takes away part of
  // the model's displacement there (the "o"), so the rest, corners dropping and the mouth
  // closing, may be scaled further.
  double max_gain_less_happy = 2.5;
  double first_gain = 2.0;  // the first gain tried (the predictor sees about half of a shift)
  // Sorted, non-zero. With no node on a change's side of zero, each change is calibrated
  // exactly (and cached).
  std::vector<double> nodes = {-3, -2, -1.5, -1, -0.5, 0.5, 1, 1.5, 2, 3};
  // When the face's change `reached` at ±reach_node (one re-fit at first_gain: a lower
  // bound of what that node's calibration reaches) falls short of reach_node, each node n inside it aims at
  // sign(n) min(|n|, |reached| sqrt(|n| / reach_node)) instead of n: a face that cannot
  // reach 2 still changes more from +1 to +2, and its gain is chosen among those whose
  // change stays below |reached|. 0: every node aims at itself.
  double reach_node = 2.0;
  // A node's gain is chosen among the tried gains whose change has the node's sign (and
  // stays below the reach, above); when none has, up to extra_steps halved gains (down to
  // 0.05) are tried: faces that barely respond often see a small warp the right way.
  int extra_steps = 2;
  // Happier nodes with n >= redetect_from end with a check by the HOG detector run again
  // on the edited photo (LandmarkDetector::boxes_nearby: the full detector's scan around
  // the face's box, the box overlapping the face's most), as eval-edit measures: warps
  // often move the HOG box, and a moved box re-fits the edit differently. 2 (so +2, +3):
  // checking every node costs the LFW batch at D = +1 25 % more CPU, below its 120 photos/s
  // (docs/design/hog-redetection.md). When the box found is not the face's, the node is
  // calibrated again with that re-detection, and the predictor in the box found, at every
  // re-fit. The reach of a reach node from redetect_from on is re-detected alike. 0: never
  // (the box re-fit only).
  double redetect_from = 2.0;
  // The same for less happy nodes (n <= -redetect_from_less_happy): 0.5, every node (seed
  // 3's monotonicity rose from 97.5 to 98.5 %, seed 2's stayed 97.7 %); a batch at D < 0
  // pays for it (LFW at D = -1: about 118 photos/s against 133 at D = +1).
  double redetect_from_less_happy = 0.5;
};

class FaceEditor {
 public:
  // Detects every face of `photo` with `detector` (not thread safe: one per thread) and
  // scores each with `model`; a clone of `detector` verifies edits (closed loop). A photo
  // without a face is valid: it has face_count() == 0 and renders unchanged. With a null
  // model the faces are not scored and only render_landmarks works (moved_landmarks/render
  // throw std::logic_error).
  FaceEditor(Photo photo, std::shared_ptr<const FaceModel> model, LandmarkDetector& detector);
  // With faces found elsewhere (a landmark cache, another detector run): scores them.
  // Without `verifier` there is nothing to close the loop with: edits are open loop.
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
  // gain(face, delta), for delta < 0 kept from rounding the mouth (keep_mouth_from_rounding),
  // bounded softly by max_shift(), eyes kept open (keep_eyes_open), inner lips uncrossed
  // (keep_lips_apart), for delta > 0 a closed mouth kept closed (keep_closed_mouth_closed):
  // the rules of landmark_plausibility.h.
  // delta = 0 gives the detected landmarks.
  Landmarks moved_landmarks(int face, double delta) const;
  // The factor on the model's displacement for `delta` (1 when calibration is off, there
  // is no verifier or delta = 0). The first call for a node calibrates it (slow: a few
  // warps and re-fits of the face); later calls read the cache.
  double gain(int face, double delta) const;
  // The strength change the landmark detector finds when face `face` alone is warped to
  // `moved` (and, with the model's MouthTexture, shaded for a strength change of
  // `texture_change`): the shape predictor re-fitted in the face's box on the edited 8-bit
  // pixels, scored with FaceModel::score, minus the face's score. With `redetect`, the
  // predictor fits in the box the HOG detector finds again on the edited photo around the
  // face (LandmarkDetector::detect_nearby, then overlapping_face of the face's box; the
  // face's box when it finds none). Needs a verifier (std::logic_error otherwise).
  double verified_change(int face, const Landmarks& moved, double texture_change = 0.0, bool redetect = false) const;
  bool can_verify() const { return verifier_.has_value(); }

  // What the edit of face `face` by `delta` reaches: the face's strength as the landmark
  // detector and the model see it in the edited photo, for a front end to show beside (or
  // instead of) the request score.strength + delta. The face alone is edited as render()
  // edits it (moved_landmarks(face, delta), the same texture change), the HOG detector is
  // run again around it (LandmarkDetector::boxes_nearby, the face's box when it finds none
  // there), the shape predictor fitted in that box and the result scored with
  // FaceModel::score: what `eval-edit` measures, face by face. delta = 0 gives
  // score.strength exactly.
  // Cost: gain(face, delta) first (the first visit of a calibration node calibrates it,
  // see gain()); then one warp of the face's neighbourhood, one nearby HOG scan and one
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
  // texture_weight() * delta * min(1, gain(face, delta)) (MouthTexture::apply).
  // delta = 0 returns the pixels exactly.
  cv::Mat render(double delta) const;
  // One change per face (deltas.size() == face_count(), else InvalidArgument).
  cv::Mat render(const std::vector<double>& deltas) const;
  // Each face warped from its detected landmarks to `moved` (one set per face), geometry
  // only: for displacements that do not come from the model (tests, manual tools).
  cv::Mat render_landmarks(const std::vector<Landmarks>& moved) const;
  // render(deltas) into `output`, reusing its buffer: when `output` already has the
  // photo's size and type, only the face regions are rewritten, so everything else must
  // still hold the photo's pixels (as a previous render_into left it). Otherwise `output`
  // becomes a copy of the photo first. The fast path for a live slider on large photos.
  void render_into(const std::vector<double>& deltas, cv::Mat& output) const;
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
  bool edits(int face) const;
  bool force() const { return force_; }
  void set_force(bool force) { force_ = force; }  // edit the skipped faces too

  const EditCalibration& calibration() const { return calibration_; }
  // Forgets every calibrated gain.
  void set_calibration(const EditCalibration& calibration);

 private:
  struct Calibrated {
    double gain = 1.0;    // the factor kept for a node
    double change = 0.0;  // its verified change
  };
  struct GainCache {
    std::mutex mutex;
    std::vector<std::map<double, Calibrated>> nodes;  // per face: node -> its calibration
    std::vector<std::map<double, double>> reached;    // per face: reach node -> its change at first_gain
    // per face: (delta, redetect) -> reached_strength
    std::vector<std::map<std::pair<double, bool>, std::optional<double>>> strengths;
    std::vector<LandmarkDetector> detectors;          // idle clones of the verifier for redetection
    std::once_flag grey_once;
    cv::Mat grey;  // the photo as the detector reads it, for redetection (made on its first use)
  };
  // Face `face` alone warped to `moved` and shaded, in its neighbourhood of detection_.
  struct EditedCrop {
    cv::Rect crop;   // in the photo
    cv::Mat pixels;  // detection_(crop), edited
  };
  EditedCrop edited_crop(int face, const Landmarks& moved, double texture_change) const;
  // The whole photo in grey with `edited` in place.
  cv::Mat edited_grey(const EditedCrop& edited) const;
  // The box the HOG detector finds again for the face on the photo with `edited` in place
  // (LandmarkDetector::boxes_nearby, overlapping_box), or the face's box when it finds none.
  cv::Rect redetected_box(int face, const EditedCrop& edited) const;
  // The verified change of `edited` with the shape predictor fitted in `box`.
  double change_in(int face, const EditedCrop& edited, const cv::Rect& box) const;
  // A clone of the verifier for one redetection (detect() is not thread safe), and back.
  LandmarkDetector take_detector() const;
  void give_back(LandmarkDetector detector) const;
  void score_faces(std::vector<DetectedFace> faces);
  void forget_gains();  // the calibrated gains depend on the faces and every setting
  std::vector<Landmarks> all_moved_landmarks(const std::vector<double>& deltas) const;
  Landmarks scaled_landmarks(int face, double delta, double gain) const;
  Calibrated node_result(int face, double node) const;
  double node_gain(int face, double node) const;
  // The verified change at the reach node `node`: one re-fit at first_gain (cached).
  double reach(int face, double node) const;
  // Whether the calibration of `node` (or its reach) ends with the HOG re-detection's
  // check: |node| >= redetect_from (redetect_from_less_happy for node < 0), when positive.
  bool redetects(double node) const;
  // The gain for the model's displacement for `delta` whose verified change comes closest
  // to `target` among those of target's sign below `ceiling` (any, if none is), with the
  // HOG re-detection's final check from redetect_from on.
  Calibrated calibrate(int face, double delta, double target, double ceiling) const;
  // The same with the box re-fit, or the HOG re-detection at every re-fit (`redetect`);
  // the edit at the gain kept into `kept` when given (empty when no gain re-fitted).
  Calibrated calibrate_with(int face, double delta, double target, double ceiling, bool redetect,
                            EditedCrop* kept = nullptr) const;
  // The strength change the texture is applied for, for a change `delta` at `gain`.
  static double texture_change(double delta, double gain);
  // The model's texture change for `delta` on face `face` warped to `moved`, inside `region`.
  void add_texture(cv::Mat& image, int face, const Landmarks& moved, double delta, const cv::Rect& region) const;

  Photo photo_;
  std::shared_ptr<const FaceModel> model_;
  std::vector<EditorFace> faces_;
  std::optional<LandmarkDetector> verifier_;
  cv::Mat detection_;  // detection_image(photo_.pixels): what the verifier fits and scores
  std::vector<double> contrast_;  // per face: its mouth crop's grey spread (0: no texture change)
  FlowWarpSettings warp_settings_;
  double max_shift_ = 0.25;
  double texture_weight_ = 1.0;
  bool force_ = false;
  EditCalibration calibration_;
  std::unique_ptr<GainCache> cache_;
};

}  // namespace emotune
