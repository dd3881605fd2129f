#pragma once
// Held-out ranker trials: the pairs a ranker trained on some takes orders among others.
// Shared by the trainer's choice of a pooled ranker's scaling (choose_ranker_scaling) and
// the evaluation's ranking protocols; internal to the motion library.
// Thread safety: functions of their arguments; safe from many threads at once.
#include <cmath>
#include <cstdint>
#include <string>
#include <utility>
#include <vector>

#include "emotune/core/pairs.h"
#include "emotune/motion/motion_model_trainer.h"

namespace emotune::motion {

// Class levels on `scale` of the takes `idx`.
std::vector<int> levels_of(const std::vector<Take>& takes, const std::vector<int>& idx, const EmotionScale& scale);
// The ordered pairs (different levels, no similar pairs) among `levels`.
std::vector<emotune::RankPair> ordered_pairs(const std::vector<int>& levels);

struct Trial {
  double accuracy = NAN;
  int pairs = 0;
  double seconds = 0.0;
  std::string scaling;
};

// A ranker trained (as `trainer` says, its scaling chosen on `train` when Chosen) on the
// `train` takes with `fraction` of their pairs, tested on the ordered pairs of `test`.
Trial ranker_trial(const std::vector<Take>& takes, const std::vector<Matrix>& features, const EmotionScale& scale,
                   const MotionModelTrainer& trainer, const std::vector<int>& train, const std::vector<int>& test,
                   double fraction, std::uint64_t seed);

// One pooled-ranker trial per action of `selected` with ordered pairs: trained on the
// other actions' takes of `selected`, tested on this one's.
std::vector<std::pair<std::string, Trial>> action_out_trials(const std::vector<Take>& takes,
                                                             const std::vector<Matrix>& features,
                                                             const EmotionScale& scale, const MotionModelTrainer& trainer,
                                                             const std::vector<int>& selected);
// The share of all the trials' pairs ordered (NaN without pairs).
double pooled_accuracy(const std::vector<std::pair<std::string, Trial>>& trials);

}  // namespace emotune::motion
