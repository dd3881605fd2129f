#pragma once
// MotionModel: one (action, emotion) pair as a value. A ranker scores a motion's emotion
// strength, a regressor maps a strength back to a motion vector, and synthesis turns that
// vector into frames on the source skeleton (paper section 4; the decoder's stages are in
// motion_decoder.h). Training is motion_model_trainer.h, files motion_model_io.h.
// Thread safety: MotionModel is a value (it holds its PCA bases, regressors and detail
// residuals: copying one costs their size); every const member may be called from many
// threads at once.
#include <optional>
#include <string>
#include <vector>

#include "emotune/core/errors.h"
#include "emotune/core/pca.h"
#include "emotune/core/rank_svm.h"
#include "emotune/core/strength_regressor.h"
#include "emotune/motion/motion.h"
#include "emotune/motion/motion_detail.h"
#include "emotune/motion/motion_exemplars.h"

namespace emotune::motion {

// What the ranker scores. The paper's motion vector depends on which phase of the action
// each keyframe caught, which costs held-out pairs within an action and most of them
// across actions; the phase-free motion_statistics do not (docs/design/statistics-ranker.md).
enum class RankerInput { MotionVector, Statistics };
const char* ranker_input_name(RankerInput input);  // "motion vector", "statistics"

// What a model's tempo sets when it rescales a synthesized motion's time.
enum class TempoTarget { MeanJointSpeed, Duration, MeanWristSpeed };
const char* tempo_target_name(TempoTarget target);  // "mean joint speed", "duration", "mean wrist speed"
inline constexpr TempoTarget kTempoTargets[] = {TempoTarget::MeanJointSpeed, TempoTarget::Duration,
                                                TempoTarget::MeanWristSpeed};

inline constexpr double kMinStrength = -0.5;
inline constexpr double kMaxStrength = 1.5;

// The tempo: strength -> log of the motion's mean joint speed (m/s over all frames and
// joints), mean wrist speed (m/s, the Hand/Wrist joints) or duration (s) as `target`
// says, a straight line through the action's takes as the decoder plays their own motion
// vectors. Eq. 2's timing of a blended or extrapolated motion vector does not follow the
// data (slower between a fast and a slow take, faster again below neutral; a class mean
// of many takes, its swings averaged away, plays too short or too slow), so synthesis
// rescales its time to the tempo (docs/design/tempo.md).
struct Tempo {
  TempoTarget target = TempoTarget::MeanJointSpeed;
  emotune::StrengthRegressor line;  // empty in a version-1 file: Eq. 2's timing as is
  // Beyond the training strengths the poses are held at the nearest end; the timing goes on
  // (TimingGoesOn) or is held too (MotionHeld): held where the data's emotion makes the
  // hands faster and the motion longer (or slower and shorter), which no uniform time
  // scaling does both of.
  enum class Beyond { TimingGoesOn, MotionHeld };
  Beyond beyond_training = Beyond::TimingGoesOn;
  bool held() const { return beyond_training == Beyond::MotionHeld; }
};

// Which keyframes the regressor and the tempo learned from: each take's own curve
// simplification, or keyframes registered in phase across the action's takes
// (MotionModelTrainer::registered_features).
enum class KeyframeSource { PerTake, Registered };

// The root-relative poses from keyframes registered in phase (strength -> registered
// motion vector), while the root's horizontal travel and the timing come from the
// model's `regressor` on per-take keyframes: registered poses step where per-take ones
// glide (an energy walk's toes), and a blend of registered vectors strays in its root path
// (docs/design/registered-poses.md).
struct RegisteredPoses {
  emotune::Pca pca;  // when use_pca
  emotune::StrengthRegressor regressor;
};

// The floor the training takes stand on: synthesis keeps every leg's ankle and toe at or
// above `height` (metres, the lowest ankle or toe of the training takes; floor_contact.h):
// blended steps otherwise put the feet through it; a walk's feet are then planted on it
// (foot_plants.h).
struct Floor {
  double height = 0.0;
};

struct MotionModel {
  std::string action, emotion;
  std::string ranker_scope;        // "per-action" or "pooled" (trained over all actions)
  int keyframes = 13;
  bool use_pca = true;
  emotune::Pca pca;                // keyframe feature (6J) -> k, when use_pca
  RankerInput ranker_input = RankerInput::Statistics;
  emotune::LinearRanker ranker;    // ranker input -> raw score
  double neutral_score = 0.0;      // mean raw score of the action's neutral takes
  double strongest_score = 1.0;    // mean raw score of the action's strongest-class takes
  emotune::StrengthRegressor regressor;  // strength -> motion vector
  KeyframeSource keyframe_source = KeyframeSource::PerTake;
  Tempo tempo;
  std::optional<RegisteredPoses> registered_poses;  // none before file version 4
  Skeleton skeleton;               // source skeleton, offsets in source units
  double metres_per_unit = 0.01;   // source length unit
  double frame_rate = 30.0;
  Vector bone_lengths;             // J, metres (median over training frames)
  std::vector<bool> rigid;         // J, bones restored after synthesis
  int root_joint = 0;              // the moving root: poses are relative to its (x, z)
  double max_joint_speed = 0.0;    // m/s, largest joint speed over the training takes
  std::optional<Floor> floor;      // none before file version 5 and without legs
  double min_training_strength = 0.0, max_training_strength = 1.0;
  // What synthesis aims at, for a user to compare with: the mean over the action's
  // neutral and strongest-class training takes of their mean hand speed (m/s,
  // motion_metrics.h); 0 before file version 7 and without hands.
  double neutral_hand_speed = 0.0, strongest_hand_speed = 0.0;
  // Detail between the keyframes from the training take nearest in strength (motion_detail.h),
  // added after the spline: a faster tempo plays it faster, the bones, the speed limit and
  // the floor then hold as without it. Empty before version 6 and where it did not help.
  MotionDetail detail;
  // One real take per class, blended in strength (motion_exemplars.h): what synthesis plays
  // when there are any (decode_exemplars); the keyframes, tempo and detail above then only
  // rank and time it. Empty before file version 8 and where a class has fewer than 3
  // training takes.
  MotionExemplars exemplars;

  // Strength of a normalized motion (a Take's motion): 0 neutral, 1 strongest class.
  double strength(const Motion& normalized) const;
  // The ranker's input for a normalized motion.
  Vector ranker_features(const Motion& normalized) const;
  // The model's motion vector at `strength`: the regressor's at the strength clamped to
  // the training strengths (beyond them a vector extrapolated from two or a few takes
  // soon leaves the data; the tempo carries the strength on). Throws std::out_of_range
  // outside [kMinStrength, kMaxStrength] with a message giving the allowed range.
  Vector motion_vector_at(double strength) const;
  // The registered motion vector at `strength` (clamped as motion_vector_at); empty
  // without registered_poses.
  Vector pose_vector_at(double strength) const;
  // The tempo at `strength` (any finite strength; clamped to the training strengths when
  // tempo.held()): a mean joint or wrist speed (m/s) or a duration (s) as tempo.target
  // says; 0 for a model without a tempo.
  double tempo_at(double strength) const;
  // Empty within [min_training_strength, max_training_strength] (with exemplars: within
  // their outermost strengths); beyond it, a sentence saying what synthesis holds there
  // (the poses at the nearest end, and the timing too when tempo.held() stops it), so a
  // user asking for 1.5 learns why it looks like 1.
  std::string beyond_training_note(double strength) const;
  // Frames at the source rate on the source skeleton, in source units, bone lengths
  // restored, placed as normalized (root starts at the origin facing +Z): the motion
  // vector at `strength` decoded (motion_decoder.h) at tempo_at(strength) with the detail
  // donor nearest the strength, or with exemplars their blend (decode_exemplars). Throws
  // as motion_vector_at.
  Motion synthesize(double strength) const;
  // synthesize without the range check, for takes the ranker scores beyond it.
  Motion synthesize_unchecked(double strength) const;
};

// "per take", "registered" or "registered poses" (travel per take): the keyframes a model learned from.
const char* keyframes_name(const MotionModel& model);

// The ranker's input row for a normalized motion `m` whose motion vector is
// `motion_vector` (unused for Statistics): what MotionModel::ranker_features and the
// trainer's ranking_vectors compute.
Vector ranker_input_row(RankerInput input, const Vector& motion_vector, const Motion& m, int root);

}  // namespace emotune::motion
