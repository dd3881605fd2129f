#include "emotune/motion/motion_training.h"

#include <cmath>
#include <map>
#include <set>

#include "emotune/motion/motion_evaluation.h"

namespace emotune::motion {

TrainingResult train_motion_models(const std::vector<Take>& takes, const MotionModelTrainer& trainer) {
  TrainingResult result;
  const std::vector<Matrix> features = trainer.features(takes);
  for (const auto& scale : emotion_scales()) {
    // Candidates: actions with a take on the scale other than the neutral one (an action
    // with only neutral takes, such as bandai1's kick, has nothing to learn from).
    std::set<std::string> actions;
    std::vector<int> on_scale;
    for (int i = 0; i < static_cast<int>(takes.size()); ++i) {
      if (scale.level(takes[i].style) < 0) continue;
      if (takes[i].style != scale.neutral) actions.insert(takes[i].action);
      on_scale.push_back(i);
    }
    if (actions.empty()) continue;
    ScopeChoice choice;
    choice.emotion = scale.name;
    choice.candidates.assign(actions.begin(), actions.end());
    MotionModelTrainer resolved = trainer;
    if (trainer.ranker_scaling == RankerScaling::Chosen) {
      std::pair<double, double> loao;
      resolved.ranker_scaling = choose_ranker_scaling(takes, features, scale, trainer, on_scale, &loao);
      if (!std::isnan(loao.first)) choice.global_loao_accuracy = loao.first, choice.zscore_loao_accuracy = loao.second;
    }
    choice.scaling = ranker_scaling_name(resolved.ranker_scaling);
    // Held-out comparison on half splits, PCA and pair settings of the trainer.
    RankingProtocol protocol;
    protocol.pair_fractions = {1.0};
    protocol.pca_components = {trainer.pca_components};
    double per_action = 0, pooled = 0;
    int n = 0;
    for (const auto& r : heldout_ranking(takes, features, scale, resolved, protocol)) {
      if (std::isnan(r.accuracy)) continue;
      if (r.method == "ranker per-action") per_action += r.accuracy, ++n;
      if (r.method == "ranker pooled") pooled += r.accuracy;
    }
    choice.measured_actions = n;
    if (n > 0) {
      choice.per_action_accuracy = per_action / n;
      choice.pooled_accuracy = pooled / n;
    }
    // Per action when it was measured on every action and ordered at least as many pairs:
    // on ties its strengths suit the action's own regressor better (held-out synthesis on
    // bandai2-energy, docs/design/statistics-ranker.md).
    const bool every_action = n == static_cast<int>(actions.size());
    choice.scope = every_action && choice.per_action_accuracy >= choice.pooled_accuracy ? "per-action" : "pooled";
    for (const auto& action : actions) {
      std::vector<int> ranker_takes;
      for (int i : on_scale)
        if (choice.scope == "pooled" || takes[i].action == action) ranker_takes.push_back(i);
      try {
        MotionModelTrainer::Times times;
        result.models.push_back(resolved.train(takes, features, scale, action, ranker_takes, choice.scope, &times));
        result.times.push_back(times);
        choice.actions.push_back(action);
      } catch (const InvalidArgument& e) {
        result.skipped.push_back(scale.name + "/" + action + ": " + e.what());
      }
    }
    result.choices.push_back(choice);
  }
  return result;
}

std::string why_no_model_can_train(const std::vector<Take>& takes) {
  std::map<std::string, std::map<std::string, int>> styles;  // action -> style -> takes
  for (const auto& t : takes) ++styles[t.action][t.style];
  for (const auto& scale : emotion_scales())
    for (const auto& [action, counts] : styles)
      if (counts.count(scale.neutral) && counts.count(scale.strongest())) return {};
  std::string found;
  for (const auto& [action, counts] : styles) {
    found += (found.empty() ? "" : "; ") + action + ":";
    for (const auto& [style, n] : counts) found += " " + style + " " + std::to_string(n);
  }
  return "no action has takes of a neutral style (normal) and of the strongest style of a scale (happy, angry or "
         "active); found " + (found.empty() ? std::string("no takes") : found);
}

}  // namespace emotune::motion
