#pragma once
// The motion evaluation protocols behind `emotune eval-motion` and docs/EVALUATION.md:
// held-out pairwise ranking (the paper's Tables 1-2), leave-one-action-out ranking, the
// crude baseline (ridge regression on raw rotation-channel statistics), keyframe
// reconstruction error, held-out synthesis error with DTW against the class-mean motion,
// and how synthesized motions respond to strength.
//
// Thread safety: the functions read their arguments only and may run on many threads at
// once. They throw what MotionModelTrainer throws (InvalidArgument, e.g. for a take with
// fewer frames than keyframes).
#include <cmath>
#include <cstdint>
#include <string>
#include <vector>

#include "emotune/motion/emotion_scale.h"
#include "emotune/motion/motion_dataset.h"
#include "emotune/motion/motion_model.h"

namespace emotune::motion {

// Take indices of one train/test split.
struct TakeSplit {
  std::vector<int> train, test;
};

// Stratified half split of the takes on `scale`: every (action, style) group with at
// least 2 takes is shuffled with `seed` and halved (the extra take of an odd group
// trains); single-take groups train. Takes off the scale are in neither part.
TakeSplit split_half(const std::vector<Take>& takes, const EmotionScale& scale, std::uint64_t seed);

// Scores of test rows from a ridge regression of class level on standardized features
// (the crude baseline; features are Take::rotation_statistics).
Vector ridge_scores(const Matrix& train, const std::vector<int>& train_levels, const Matrix& test, double ridge = 1.0);

struct RankingResult {
  std::string action, emotion;
  std::string method;          // "ranker per-action", "ranker pooled", "baseline ridge"
  std::string features;        // "PCA 40", "PCA 80", "no PCA", "rotation statistics"
  std::string scaling;         // pooled rankers: the RankerScaling used ("global", "per-action
                               // z-score"; "chosen: ..." when chosen, "mixed" when repeats differ)
  double pair_fraction = 1.0;  // share of training pairs used
  double accuracy = 0.0;       // mean over repeats of the held-out pairwise accuracy
  double worst = 0.0;          // lowest accuracy of the repeats
  int test_pairs = 0;          // ordered test pairs of one repeat
  double train_seconds = 0.0;  // mean ranker training time (PCA included)
};

struct RankingProtocol {
  int repeats = 3;
  std::vector<double> pair_fractions = {0.1, 0.3, 0.5, 0.7, 0.9};
  std::vector<int> pca_components = {40, 80, 0};  // 0 = no PCA
};

// Tables 1-2 per action on the actions that split (>= 2 takes in every class): per-action
// rankers for every PCA setting and pair fraction, the pooled ranker (PCA 40, all pairs)
// and the baseline on the same splits.
std::vector<RankingResult> heldout_ranking(const std::vector<Take>& takes, const std::vector<Matrix>& features,
                                           const EmotionScale& scale, const MotionModelTrainer& trainer,
                                           const RankingProtocol& protocol = {});

// Train on every other action, test on this action's ordered pairs; one row per action for
// the pooled ranker and the baseline, and a row with action "all" over all pairs. With
// RankerScaling::Chosen the scaling is chosen on the training actions alone (a nested
// leave-one-action-out), so the left-out action's labels play no part in it.
std::vector<RankingResult> leave_one_action_out(const std::vector<Take>& takes, const std::vector<Matrix>& features,
                                                const EmotionScale& scale, const MotionModelTrainer& trainer);

// Global or PerActionZScore for a pooled ranker on the `selected` takes: whichever orders
// more pairs leaving one of their actions out at a time (Global on ties and when fewer than
// two actions have ordered pairs). trainer.ranker_scaling is ignored; `accuracy`, when
// given, receives the two accuracies (NaN when not measurable).
RankerScaling choose_ranker_scaling(const std::vector<Take>& takes, const std::vector<Matrix>& features,
                                    const EmotionScale& scale, const MotionModelTrainer& trainer,
                                    const std::vector<int>& selected, std::pair<double, double>* accuracy = nullptr);

// Mean joint error (metres) of the spline through q keyframes, over all takes.
double keyframe_reconstruction_error(const std::vector<Take>& takes, int q);

struct SynthesisError {
  std::string action;
  double model = 0.0;       // mean DTW joint error (metres) of synthesis at the take's strength
  double class_mean = 0.0;  // same for the mean motion vector of the take's class
  double class_mean_detail = 0.0;  // the class mean with the model's detail (its donor at the take's strength)
  double detail_gain = 0.0;        // the model's detail gain (0: none)
  int takes = 0;            // test takes
};

// Per action with a split: model trained on the training half (per-action ranker), each
// test take synthesized at the strength its ranker gives it (unclamped) and compared
// with the take after DTW; the baseline decodes the training mean of the take's class
// (no detail); class_mean_detail adds the model's detail to it, to show what the detail
// itself wins and what the regressor does.
std::vector<SynthesisError> heldout_synthesis_error(const std::vector<Take>& takes, const std::vector<Matrix>& features,
                                                    const EmotionScale& scale, const MotionModelTrainer& trainer,
                                                    std::uint64_t seed = 1);

struct StrengthResponse {
  std::vector<double> strengths;     // kMinStrength .. kMaxStrength in steps of 0.1
  std::vector<double> wrist_speed;   // mean speed of the wrist/hand joints, m/s
  std::vector<double> duration;      // seconds
  double rho_wrist_speed = 0.0, rho_duration = 0.0;  // Spearman rho against strength
  double worst_bone_error = 0.0;     // largest relative deviation of a rigid bone
  double peak_joint_speed = 0.0;     // m/s over all strengths
  double speed_limit = 0.0;          // 1.2 x the training maximum
  bool finite = true;                // no NaN or infinity anywhere
};

// Joints named like a wrist or hand ("Hand", "Wrist", case-insensitive), not those below
// one (finger joints such as LeftHandIndex1 under LeftHand).
std::vector<int> wrist_joints(const Skeleton& skeleton);

StrengthResponse strength_response(const MotionModel& model);

// Mean over frames and wrist_joints of their speed (m/s) in a motion in metres; 0 when it
// has no wrist or a single frame.
double mean_wrist_speed(const Motion& metres);

// What the data say for one action on one scale: the mean over takes of the mean wrist
// speed (m/s) and of the duration (s), for its neutral and its strongest-class takes
// (NaN when the action has none of a class).
struct ClassMotion {
  double neutral_wrist_speed = NAN, strongest_wrist_speed = NAN;
  double neutral_duration = NAN, strongest_duration = NAN;
};
ClassMotion class_motion(const std::vector<Take>& takes, const EmotionScale& scale, const std::string& action);

}  // namespace emotune::motion
