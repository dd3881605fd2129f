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
#include "emotune/motion/motion_metrics.h"
#include "emotune/motion/motion_model.h"
#include "emotune/motion/motion_model_trainer.h"
#include "emotune/motion/motion_response.h"

namespace emotune::motion {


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


// What the data say for one action on one scale: the mean over takes of the mean wrist
// speed (m/s) and of the duration (s), for its neutral and its strongest-class takes
// (NaN when the action has none of a class).
struct ClassMotion {
  double neutral_wrist_speed = NAN, strongest_wrist_speed = NAN;
  double neutral_duration = NAN, strongest_duration = NAN;
};
ClassMotion class_motion(const std::vector<Take>& takes, const EmotionScale& scale, const std::string& action);


// Per action that splits (as heldout_synthesis_error): the model trained on the training
// half of split_half(seed) (per-action ranker), measured against the test half's takes.
std::vector<Expressiveness> heldout_expressiveness(const std::vector<Take>& takes, const std::vector<Matrix>& features,
                                                   const EmotionScale& scale, const MotionModelTrainer& trainer,
                                                   std::uint64_t seed = 1);

}  // namespace emotune::motion
