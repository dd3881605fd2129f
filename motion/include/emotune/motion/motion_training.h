#pragma once
// Training every model a data set supports (what `emotune train-motion` does): for each
// emotion scale, every action with a take of the scale other than the neutral one is a
// candidate, and gets a model if it has a neutral and a strongest-class take.
// The ranker is per action or pooled over actions, whichever orders more held-out pairs
// on half splits (mean over 3 seeds, the trainer's PCA and settings); per action needs
// every action to have two takes in every class (else it cannot be measured, and a
// ranker on one take per class is no ranker): otherwise pooled. Ties go to per-action.
// A pooled ranker's RankerScaling, when Chosen, is chosen once per scale by
// leave-one-action-out over the scale's takes (choose_ranker_scaling).
//
// Thread safety: plain values; the functions read their arguments only and may run on
// many threads at once.
#include <string>
#include <vector>

#include "emotune/motion/motion_model.h"
#include "emotune/motion/motion_model_trainer.h"

namespace emotune::motion {

struct ScopeChoice {
  std::string emotion;
  std::string scope;                // "per-action" or "pooled"
  double per_action_accuracy = -1;  // -1 when not measurable
  double pooled_accuracy = -1;
  int measured_actions = 0;         // actions the two were compared on
  std::string scaling;              // pooled: the RankerScaling used ("global", "per-action z-score")
  double global_loao_accuracy = -1, zscore_loao_accuracy = -1;  // -1 when not measured
  std::vector<std::string> actions;  // the models trained
  std::vector<std::string> candidates;  // the actions a model was tried for
};

struct TrainingResult {
  std::vector<MotionModel> models;
  std::vector<MotionModelTrainer::Times> times;  // one per model
  std::vector<ScopeChoice> choices;
  std::vector<std::string> skipped;  // "<emotion>/<action>: why"
};

TrainingResult train_motion_models(const std::vector<Take>& takes, const MotionModelTrainer& trainer);

// Empty when some action has takes of a scale's neutral and strongest classes (a model can
// be tried); else why not, with the classes found per action ("walk: happy 3, sad 2").
std::string why_no_model_can_train(const std::vector<Take>& takes);

}  // namespace emotune::motion
