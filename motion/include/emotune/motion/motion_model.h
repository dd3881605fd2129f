#pragma once
// MotionModel: one (action, emotion) pair. A ranker scores a motion's emotion strength, a
// regressor maps a strength back to a motion vector, and synthesis turns that vector into
// frames on the source skeleton (paper section 4). MotionModelTrainer holds the settings.
//
// Thread safety: MotionModel and MotionModelTrainer are values (a model holds its PCA
// bases, regressors and detail residuals: copying one costs their size); every const
// member may be called from many threads at once. The file functions read or write only
// their own file.
#include <string>
#include <vector>

#include "emotune/core/errors.h"
#include "emotune/core/pca.h"
#include "emotune/core/rank_svm.h"
#include "emotune/core/strength_regressor.h"
#include "emotune/motion/action_scales.h"
#include "emotune/motion/emotion_scale.h"
#include "emotune/motion/motion.h"
#include "emotune/motion/motion_dataset.h"
#include "emotune/motion/motion_detail.h"

namespace emotune::motion {

// What the ranker scores. The paper's motion vector depends on which phase of the action
// each keyframe caught, which costs held-out pairs within an action and most of them
// across actions; the phase-free motion_statistics do not (docs/design/statistics-ranker.md).
enum class RankerInput { MotionVector, MotionVectorAndStatistics, Statistics };
const char* ranker_input_name(RankerInput input);  // "motion vector", ...

// How a pooled ranker's inputs are scaled before training. Global: the trainer's column
// standardization only. PerActionZScore: first each input z-scored over the takes of its
// own action (labels unused), so the ranker learns how a take differs from its action's
// typical take rather than how actions differ. Chosen: whichever of the two orders more
// pairs leaving one training action out at a time (measured on the training takes only).
enum class RankerScaling { Global, PerActionZScore, Chosen };
const char* ranker_scaling_name(RankerScaling scaling);  // "global", ...

// What a model's tempo sets when it rescales a synthesized motion's time.
enum class TempoTarget { MeanJointSpeed, Duration, MeanWristSpeed };
const char* tempo_target_name(TempoTarget target);  // "mean joint speed", "duration", "mean wrist speed"

inline constexpr double kMinStrength = -0.5;
inline constexpr double kMaxStrength = 1.5;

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
  // The tempo: strength -> log of the motion's mean joint speed (m/s over all frames and
  // joints), mean wrist speed (m/s, the Hand/Wrist joints) or duration (s) as tempo_target
  // says, a straight line through the action's takes as the
  // decoder plays their own motion vectors. Eq. 2's timing of a blended or extrapolated
  // motion vector does not follow the data (slower between a fast and a slow take, faster
  // again below neutral; a class mean of many takes, its swings averaged away, plays
  // too short or too slow), so synthesis rescales its time to the tempo.
  TempoTarget tempo_target = TempoTarget::MeanJointSpeed;
  emotune::StrengthRegressor tempo;  // empty in a version-1 file: Eq. 2's timing as is
  // The tempo held at the ends of the training strengths beyond them, as the poses are:
  // set where the data's emotion makes the hands faster and the motion longer (or slower
  // and shorter), which no uniform time scaling does both of (false in version 1-2 files).
  bool tempo_held = false;
  // Learned from keyframes registered in phase across the action's takes
  // (MotionModelTrainer::registered_features) rather than per take (false before version 3).
  bool keyframes_registered = false;
  // The root-relative poses from keyframes registered in phase (pose_pca, pose_regressor:
  // strength -> registered motion vector), the root's horizontal travel and the timing from
  // `regressor` on per-take keyframes: registered poses step where per-take ones glide
  // (an energy walk's toes), and a blend of registered vectors strays in its root path
  // (docs/design/registered-poses.md). False before version 4.
  bool registered_poses = false;
  emotune::Pca pose_pca;           // when use_pca
  emotune::StrengthRegressor pose_regressor;
  Skeleton skeleton;               // source skeleton, offsets in source units
  double metres_per_unit = 0.01;   // source length unit
  double frame_rate = 30.0;
  Vector bone_lengths;             // J, metres (median over training frames)
  std::vector<bool> rigid;         // J, bones restored after synthesis
  int root_joint = 0;              // the moving root: poses are relative to its (x, z)
  double max_joint_speed = 0.0;    // m/s, largest joint speed over the training takes
  // Synthesis keeps every leg's ankle and toe at or above floor_height (metres, the lowest
  // ankle or toe of the training takes; floor_contact.h): blended steps otherwise put the
  // feet through the takes' floor; a walk's feet are then planted on it (foot_plants.h).
  // False in files before version 5 and without legs.
  bool feet_above_floor = false;
  double floor_height = 0.0;
  double min_training_strength = 0.0, max_training_strength = 1.0;
  // Detail between the keyframes from the training take nearest in strength (motion_detail.h),
  // added after the spline: a faster tempo plays it faster, the bones, the speed limit and
  // the floor then hold as without it. Empty before version 6 and where it did not help.
  MotionDetail detail;

  // Strength of a normalized motion (a Take's motion): 0 neutral, 1 strongest class.
  double strength(const Motion& normalized) const;
  // The ranker's input for a normalized motion.
  Vector ranker_features(const Motion& normalized) const;
  // The model's motion vector at `strength`: the regressor's at the strength clamped to
  // the training strengths (beyond them a vector extrapolated from two or a few takes
  // soon leaves the data; the tempo carries the strength on). Throws std::out_of_range
  // outside [kMinStrength, kMaxStrength] with a message giving the allowed range.
  Vector motion_vector_at(double strength) const;
  // The tempo at `strength` (any finite strength; clamped to the training strengths when
  // tempo_held): a mean joint or wrist speed (m/s) or a duration (s) as tempo_target
  // says; 0 for a model without a tempo.
  double tempo_at(double strength) const;
  // Empty within [min_training_strength, max_training_strength]; beyond it, a sentence
  // saying what synthesis holds there (the poses at the nearest end, and the timing too
  // when tempo_held), so a user asking for 1.5 learns why it looks like 1.
  std::string beyond_training_note(double strength) const;
  // Frames at the source rate on the source skeleton, in source units, bone lengths
  // restored, placed as normalized (root starts at the origin facing +Z): the motion
  // vector at `strength` timed to tempo_at(strength) (with registered_poses: the travel
  // so timed, the registered poses over its duration). Throws as motion_vector_at.
  Motion synthesize(double strength) const;
  // synthesize without the range check, for takes the ranker scores beyond it.
  Motion synthesize_unchecked(double strength) const;
  // Decoding shared by synthesize and the class-mean baseline: Eq. 2's keyframe timing,
  // uniformly rescaled to `tempo` (tempo_target's units) when it is positive, then
  // slowed where a joint would outrun max_joint_speed; then `donor`'s detail added at
  // detail.gain (none when null; add_detail), bones restored, its amplitude cut per
  // segment where it would outrun max_joint_speed (the timing stays); feet then kept above
  // the floor when feet_above_floor. With `pose_vector` (a registered
  // motion vector, for registered_poses) the root-relative poses are that vector's,
  // decoded to the same duration with the detail, and the root's (x, z) path is
  // motion_vector's, resampled to their frames; without it, motion_vector's own poses.
  // Last, with `plant_feet` and feet_above_floor, a walk's feet are planted
  // (plant_walking_feet); the tempo is fitted on decodes without it (the timing is the
  // keyframes'; the feet are placed after).
  Motion decode(const Vector& motion_vector, double tempo = 0.0, const Vector* pose_vector = nullptr,
                const DetailDonor* donor = nullptr, bool plant_feet = true) const;
};

// "per take", "registered" or "registered poses" (travel per take): the keyframes a model learned from.
const char* keyframes_name(const MotionModel& model);

// Settings. pca_components 0 = no PCA.
struct MotionModelTrainer {
  int keyframes = 13;
  int pca_components = 40;
  RankerInput ranker_input = RankerInput::Statistics;
  RankerScaling ranker_scaling = RankerScaling::Chosen;  // pooled rankers only
  double ranker_C = 0.1;
  // The paper's MLP (10 tanh units, Levenberg-Marquardt) with weight decay 1 on the
  // standardized data: nearly unregularized, it overfits between the ~30 takes of an
  // action and synthesized motions fly off (held-out DTW error far worse).
  emotune::MlpRegressorTrainer regressor = regularized_mlp();
  int min_samples_for_mlp = 12;
  // The MLP's weight decay: the one of these with the least motion-vector error over
  // `regressor_folds` folds of the action's takes (stratified by class; the ranker's
  // strengths as they are). How much an action's within-class strengths say about its
  // motion differs: a pooled ranker spreads them more, and an MLP at weight decay 1 then
  // fits that spread (a run's held-out synthesis then loses to the class mean).
  // Empty: regressor.weight_decay as is.
  std::vector<double> weight_decays = {1, 3, 10, 30};
  int regressor_folds = 5;
  static emotune::MlpRegressorTrainer regularized_mlp() {
    emotune::MlpRegressorTrainer t;
    t.weight_decay = 1.0;
    return t;
  }

  // Which keyframes the regressor and the tempo learn from (the ranker's motion vectors,
  // when it scores any, are always per take): PerTake, each take's own curve
  // simplification; Registered, keyframes registered in phase across the action's takes
  // (registered_features); Chosen, registered where their synthesis changes more of
  // wrist speed and duration monotonically the data's way (fit_tempo's count, on the
  // training takes), per take otherwise, and then, for actions whose takes travel (root
  // >= 0.3 m/s in a straight line), registered poses instead where they
  // reproduce the takes' limb speeds (root-relative mean joint speed at each take's
  // strength) better by more than 0.01 mean squared log ratio without a lower count;
  // RegisteredPoses, per take for the travel and the timing and registered for the
  // root-relative poses (MotionModel::registered_poses).
  enum class KeyframeChoice { PerTake, Registered, Chosen, RegisteredPoses };
  KeyframeChoice keyframe_choice = KeyframeChoice::Chosen;

  // The detail layer (MotionModel::detail): `detail_donors_per_class` donors from each
  // class of the action's takes, evenly spread over the class's strengths (all of them
  // when it has fewer; 0 = no detail), their residuals on the keyframes the poses were
  // learned from. Its gain is the one of `detail_gains` with the least held-out DTW error
  // in a cross-validation on the action's takes (each of `detail_cv_seeds` halves them
  // with split_half; a model trained on one half, detail at gain 1, synthesizes the other
  // half's takes at their strengths), kept only where it beats no detail by more than 1 %;
  // no detail where a half lacks a class (one take per class: bandai1). A single
  // candidate is used as it is, without the cross-validation.
  int detail_donors_per_class = 3;
  std::vector<double> detail_gains = {0.5, 1.0};
  std::vector<std::uint64_t> detail_cv_seeds = {101, 102};

  // Keyframe features of every take (q x 6J each, keyframes per take), computed once and
  // shared by the calls below. Throws InvalidArgument naming a take with fewer than
  // q frames.
  std::vector<Matrix> features(const std::vector<Take>& takes) const;

  // Keyframe features of the selected takes (in that order) at keyframes registered in
  // phase among them (keyframe_registration.h): each take aligned by DTW to their medoid,
  // the keyframes chosen by curve simplification over all of them in the medoid's time.
  // Throws as features().
  std::vector<Matrix> registered_features(const std::vector<Take>& takes, const std::vector<int>& selected) const;
  // The frame indices of those registered keyframes, one list per selected take.
  std::vector<std::vector<int>> registered_keyframe_indices(const std::vector<Take>& takes,
                                                            const std::vector<int>& selected) const;

  // PCA on the keyframe features of the selected takes (nothing when pca_components 0).
  emotune::Pca fit_pca(const std::vector<Matrix>& features, const std::vector<int>& selected) const;
  // Motion vectors (rows) of the selected takes.
  Matrix motion_vectors(const std::vector<Matrix>& features, const std::vector<int>& selected,
                        const emotune::Pca* pca) const;
  // Ranker inputs (rows) of the selected takes, as ranker_input says.
  Matrix ranking_vectors(const std::vector<Take>& takes, const std::vector<Matrix>& features,
                         const std::vector<int>& selected, const emotune::Pca* pca) const;
  // ranking_vectors, z-scored per action when ranker_scaling is PerActionZScore (`scales`
  // first learns the actions it has not seen from these rows: the training takes' scales
  // are used for their test takes, a left-out action's come from its own takes). Throws
  // std::logic_error for Chosen: resolve it first (choose_ranker_scaling).
  Matrix scaled_ranking_vectors(const std::vector<Take>& takes, const std::vector<Matrix>& features,
                                const std::vector<int>& selected, const emotune::Pca* pca, ActionScales* scales) const;
  // A RankSVM on standardized columns (the scaling folded back into the weights) with
  // class levels per row and `pair_fraction` of the pairs; empty weights when the rows
  // form no ordered pair.
  emotune::LinearRanker train_ranker(const Matrix& vectors, const std::vector<int>& levels,
                                     double pair_fraction = 1.0, std::uint64_t seed = 1) const;

  // The model for `action`: ranker trained on `ranker_takes` (the action's takes for a
  // per-action ranker, all actions' for a pooled one), PCA on the action's takes (on
  // `ranker_takes` when the ranker scores motion vectors, which then share one basis),
  // the regressor on the action's takes. A per-action z-scored pooled ranker keeps its
  // weights divided by the action's scales (the mean shift cancels in the strength
  // units). Chosen is resolved on `ranker_takes` (choose_ranker_scaling); a per-action
  // ranker is always Global. Throws InvalidArgument when the action lacks the
  // neutral or the strongest class of `scale`.
  // `times`, when given, receives the seconds spent on PCA + ranker and on the regressor.
  struct Times {
    double ranker = 0.0, regressor = 0.0;
  };
  MotionModel train(const std::vector<Take>& takes, const std::vector<Matrix>& features,
                    const EmotionScale& scale, const std::string& action,
                    const std::vector<int>& ranker_takes, const std::string& ranker_scope,
                    Times* times = nullptr) const;
};

// Model files (YAML, format "emotune-motion-model", version 6: version 5 lacks the detail
// (its residuals in whole millimetres), version 4 the floor too,
// version 3 registered_poses too, version 2 tempo_held and keyframes_registered too,
// version 1 the tempo too; all still load) via core's model_io.
// save_motion_model replaces an existing file (atomically: save_model_file); throws
// FileError when it cannot be written, InvalidArgument for a vector or matrix holding a
// non-finite value.
void save_motion_model(const std::string& path, const MotionModel& model);
MotionModel load_motion_model(const std::string& path);  // ModelFormatError on bad files
// The same from the text of a model file; `name` names it in errors, and its extension
// picks the parser as for a file (core's parse_model_text). Throws ModelFormatError.
MotionModel parse_motion_model(const std::string& text, const std::string& name);

// The names of the model in `path`, read from the head of the file alone (not the model:
// the cost does not grow with the file). ModelFormatError for a head load_motion_model
// would refuse (format, version, the names); the rest is checked when the model is loaded.
struct MotionModelNames {
  std::string action, emotion, ranker_scope;
};
MotionModelNames read_motion_model_names(const std::string& path);

}  // namespace emotune::motion
