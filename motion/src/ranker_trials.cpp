#include "ranker_trials.h"

#include <chrono>
#include <set>

#include "emotune/core/metrics.h"

namespace emotune::motion {

std::vector<int> levels_of(const std::vector<Take>& takes, const std::vector<int>& idx, const EmotionScale& scale) {
  std::vector<int> levels;
  for (int i : idx) levels.push_back(scale.level(takes[i].style));
  return levels;
}

std::vector<emotune::RankPair> ordered_pairs(const std::vector<int>& levels) {
  emotune::PairSampling all;
  all.include_similar = false;
  return emotune::pairs_from_classes(levels, all).ordered;
}

Trial ranker_trial(const std::vector<Take>& takes, const std::vector<Matrix>& features, const EmotionScale& scale,
                   const MotionModelTrainer& trainer, const std::vector<int>& train, const std::vector<int>& test,
                   double fraction, std::uint64_t seed) {
  Trial t;
  const auto test_pairs = ordered_pairs(levels_of(takes, test, scale));
  t.pairs = static_cast<int>(test_pairs.size());
  if (test_pairs.empty() || train.empty()) return t;
  const auto start = std::chrono::steady_clock::now();
  MotionModelTrainer resolved = trainer;
  if (trainer.ranker_scaling == RankerScaling::Chosen)
    resolved.ranker_scaling = choose_ranker_scaling(takes, features, scale, trainer, train);
  t.scaling = ranker_scaling_name(resolved.ranker_scaling);
  if (trainer.ranker_scaling == RankerScaling::Chosen) t.scaling = "chosen: " + t.scaling;
  const emotune::Pca pca = trainer.fit_pca(features, train);
  const emotune::Pca* p = trainer.pca_components > 0 ? &pca : nullptr;
  ActionScales scales;
  const emotune::LinearRanker ranker = resolved.train_ranker(
      resolved.scaled_ranking_vectors(takes, features, train, p, &scales), levels_of(takes, train, scale), fraction, seed);
  t.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  if (ranker.weights.size() == 0) return t;
  t.accuracy =
      emotune::pairwise_accuracy(ranker.score(resolved.scaled_ranking_vectors(takes, features, test, p, &scales)), test_pairs);
  return t;
}

std::vector<std::pair<std::string, Trial>> action_out_trials(const std::vector<Take>& takes,
                                                             const std::vector<Matrix>& features,
                                                             const EmotionScale& scale, const MotionModelTrainer& trainer,
                                                             const std::vector<int>& selected) {
  std::vector<std::pair<std::string, Trial>> out;
  std::set<std::string> actions;
  for (int i : selected) actions.insert(takes[i].action);
  for (const auto& action : actions) {
    std::vector<int> train, test;
    for (int i : selected) (takes[i].action == action ? test : train).push_back(i);
    const Trial t = ranker_trial(takes, features, scale, trainer, train, test, 1.0, 1);
    if (t.pairs > 0 && !std::isnan(t.accuracy)) out.emplace_back(action, t);  // no pairs, or nothing to train on
  }
  return out;
}

double pooled_accuracy(const std::vector<std::pair<std::string, Trial>>& trials) {
  double hits = 0;
  int pairs = 0;
  for (const auto& [action, t] : trials) hits += t.accuracy * t.pairs, pairs += t.pairs;
  return pairs > 0 ? hits / pairs : NAN;
}
RankerScaling choose_ranker_scaling(const std::vector<Take>& takes, const std::vector<Matrix>& features,
                                    const EmotionScale& scale, const MotionModelTrainer& trainer,
                                    const std::vector<int>& selected, std::pair<double, double>* accuracy) {
  MotionModelTrainer global = trainer, zscore = trainer;
  global.ranker_scaling = RankerScaling::Global;
  zscore.ranker_scaling = RankerScaling::PerActionZScore;
  const auto global_trials = action_out_trials(takes, features, scale, global, selected);
  const double g = global_trials.size() >= 2 ? pooled_accuracy(global_trials) : NAN;
  const double z = global_trials.size() >= 2 ? pooled_accuracy(action_out_trials(takes, features, scale, zscore, selected))
                                             : NAN;
  if (accuracy) *accuracy = {g, z};
  return z > g ? RankerScaling::PerActionZScore : RankerScaling::Global;
}

}  // namespace emotune::motion
