#pragma once
// The closed loop's gain calibration (docs/editing.md "Closed loop"): for a face and a
// change `delta`, the factor on the model's displacement ("gain") whose edit the landmark
// detector, run again on the edited pixels, sees closest to the request. dlib's predictor
// sees only part of a warp's shift (its shape prior pulls towards the mean), so the
// open-loop edit falls short of the request.
//
// ClosedLoopCalibration owns its settings (EditCalibration), the cache of calibrated nodes
// and reaches, and the verifier with the clones of it that re-detect (a DetectorPool).
// It does not edit: FaceEditor hands it the edit at a gain (EditAtGain) with every call
// that may calibrate.
#include <functional>
#include <map>
#include <memory>
#include <mutex>
#include <optional>
#include <vector>

#include <opencv2/core.hpp>

#include "emotune/face/detector_pool.h"
#include "emotune/face/face_model.h"
#include "emotune/face/landmark_detector.h"

namespace emotune {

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
  double first_gain = 2.0;  // the first gain tried (the predictor sees part of a shift: docs/editing.md "Closed loop")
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
  // checking every node costs the LFW batch too much time for its throughput goal
  // (docs/design/hog-redetection.md). When the box found is not the face's, the node is
  // calibrated again with that re-detection, and the predictor in the box found, at every
  // re-fit. The reach of a reach node from redetect_from on is re-detected alike. 0: never
  // (the box re-fit only).
  double redetect_from = 2.0;
  // The same for less happy nodes (n <= -redetect_from_less_happy): 0.5, every node, for
  // the monotonicity of less happy edits (docs/design/hog-redetection.md); a batch at
  // D < 0 pays for it in throughput (docs/BENCHMARKS.md "Face editing").
  double redetect_from_less_happy = 0.5;
};

// One face alone edited, in its neighbourhood of the photo the verifier reads.
struct EditedCrop {
  cv::Rect crop;   // in the photo
  cv::Mat pixels;  // the photo's crop, edited
};

// Thread safety: after construction, set_faces() and set_settings(), every const member may
// be called from many threads at once (a GUI thread pool rendering previews, say): the
// caches are guarded by a lock, and a calibration runs outside it (two threads asking for
// the same node compute the same result; either keeps it). set_faces(), forget() and
// set_settings() must not race with them.
class ClosedLoopCalibration {
 public:
  // What the calibration knows of a face: where it was detected and how strong it was.
  struct Face {
    cv::Rect box;
    double strength = 0.0;  // FaceModel::score before any edit
  };
  // The edit of face `face` by `delta` at `gain` (the model's displacement times `gain`,
  // warped and shaded in the face's neighbourhood of the verified photo). Throws
  // InvalidArgument when the edit is degenerate (no eye line, no mouth to crop): the
  // calibration warps no further then.
  using EditAtGain = std::function<EditedCrop(int face, double delta, double gain)>;

  // requires: `image` is the 8-bit photo the faces were found in (detection_image); it is
  // shared, not copied, and must not change. `verifier` fits the edited faces (none: every
  // gain is 1) and its clones re-detect them; `model` scores them (none: every gain is 1).
  // ensures: no faces, default settings.
  ClosedLoopCalibration(cv::Mat image, std::shared_ptr<const FaceModel> model,
                        std::optional<LandmarkDetector> verifier);

  bool has_verifier() const { return verifier_.has_value(); }
  // Whether calibrate() measures anything: enabled, with a verifier and a model.
  bool active() const { return settings_.enabled && verifier_ && model_; }

  const EditCalibration& settings() const { return settings_; }
  // ensures: settings() == `settings` with its nodes sorted and zero removed; every
  // calibrated gain is forgotten.
  void set_settings(const EditCalibration& settings);
  // ensures: the faces calibrated are `faces` (face i is faces[i]); every gain forgotten.
  void set_faces(std::vector<Face> faces);
  // Forgets every calibrated gain (what they measured has changed: a setting of the edit).
  void forget();

  // The gain for face `face` changed by `delta`: 1 when !active() or delta = 0. Else the
  // gain of the nodes around `delta` (EditCalibration), interpolated: a node not yet
  // calibrated is calibrated now (slow: a few edits, re-fits and re-scores of the face,
  // some with a re-detection) and cached; later calls only read the cache.
  // Throws std::out_of_range for a face that does not exist.
  double calibrate(int face, double delta, const EditAtGain& edit) const;

  // The verified change a calibration measured for node `delta` of face `face` with the
  // predictor in the face's box: nullopt unless active(), the node is calibrated and its
  // gain kept was so measured (always without the HOG re-detection; with it, when the HOG
  // box found on the kept edit was the face's own).
  std::optional<double> calibrated_change(int face, double delta) const;

  // The strength change the verifier finds on `edited` (face `face`): the shape predictor
  // fitted in the face's box (with `redetect`: in the box the HOG detector finds again on
  // the photo with `edited` in place, LandmarkDetector::boxes_nearby and overlapping_box,
  // the face's box when it finds none), FaceModel::score of the fit minus the face's
  // strength. requires: has_verifier() and a model. Throws InvalidArgument when the fit
  // has no eye line or no mouth to crop.
  double verified_change(int face, const EditedCrop& edited, bool redetect) const;

 private:
  struct Calibrated {
    double gain = 1.0;    // the factor kept for a node
    double change = 0.0;  // its verified change
    std::optional<double> box_change;  // its change with the predictor in the face's box, if measured
  };
  // The whole photo in grey with `edited` in place.
  cv::Mat edited_grey(const EditedCrop& edited) const;
  cv::Rect redetected_box(int face, const EditedCrop& edited) const;
  double change_in(int face, const EditedCrop& edited, const cv::Rect& box) const;
  // Whether the calibration of `node` (or its reach) ends with the HOG re-detection's
  // check: |node| >= redetect_from (redetect_from_less_happy for node < 0), when positive.
  bool redetects(double node) const;
  // Node `node` of face `face`, calibrated on its first visit.
  Calibrated node(int face, double node, const EditAtGain& edit) const;
  // The verified change at the reach node `node`: one re-fit at first_gain (cached).
  double reach(int face, double node, const EditAtGain& edit) const;
  // The gain for `delta` whose verified change comes closest to `target` among those of
  // target's sign below `ceiling` (any, if none is), with the HOG re-detection's final
  // check from redetect_from on.
  Calibrated calibrate_node(int face, double delta, double target, double ceiling, const EditAtGain& edit) const;
  // The same with the box re-fit, or the HOG re-detection at every re-fit (`redetect`);
  // the edit at the gain kept into `kept` when given (empty when no gain re-fitted).
  Calibrated calibrate_with(int face, double delta, double target, double ceiling, bool redetect,
                            const EditAtGain& edit, EditedCrop* kept = nullptr) const;

  cv::Mat image_;
  std::shared_ptr<const FaceModel> model_;
  std::optional<LandmarkDetector> verifier_;  // fit() is const and thread safe
  std::unique_ptr<DetectorPool> redetectors_;  // clones of the verifier for boxes_nearby
  EditCalibration settings_;
  std::vector<Face> faces_;

  mutable std::mutex mutex_;  // guards the caches below
  mutable std::vector<std::map<double, Calibrated>> nodes_;  // per face: node -> its calibration
  mutable std::vector<std::map<double, double>> reached_;    // per face: reach node -> its change at first_gain
  mutable std::once_flag grey_once_;
  mutable cv::Mat grey_;  // image_ as the detector reads it, for re-detection (made on its first use)
};

}  // namespace emotune
