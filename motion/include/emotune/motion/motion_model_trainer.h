#pragma once
// MotionModelTrainer: the settings and the named steps that make a MotionModel from
// labelled takes (docs/motion.md "The pipeline"), and the model selection they run
// (regressor weight decay, tempo target, keyframe source, detail gain, pooled ranker
// scaling; motion_model_selection.cpp).
#include <cstdint>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "emotune/core/errors.h"
#include "emotune/core/pca.h"
#include "emotune/core/rank_svm.h"
#include "emotune/core/strength_regressor.h"
#include "emotune/motion/action_scales.h"
#include "emotune/motion/emotion_scale.h"
#include "emotune/motion/motion_dataset.h"
#include "emotune/motion/motion_model.h"
#include "emotune/motion/motion_response.h"

namespace emotune::motion {

// How a pooled ranker's inputs are scaled before training. Global: the trainer's column
// standardization only. PerActionZScore: first each input z-scored over the takes of its
// own action (labels unused), so the ranker learns how a take differs from its action's
// typical take rather than how actions differ. Chosen: whichever of the two orders more
// pairs leaving one training action out at a time (measured on the training takes only).
enum class RankerScaling { Global, PerActionZScore, Chosen };
const char* ranker_scaling_name(RankerScaling scaling);  // "global", ...

// The trainer's settings, and its steps (used by the evaluation too); train() makes a
// model. pca_components 0 = no PCA. Thread safety: const members may run concurrently
// (they use emotune::parallel_for inside).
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
  // half's takes at their strengths, its donors' gains calibrated as calibrate_donor_gains
  // says), kept only where it beats no detail by more than 1 %;
  // no detail where a half lacks a class (one take per class: bandai1). A single
  // candidate is used as it is, without the cross-validation.
  int detail_donors_per_class = 3;
  std::vector<double> detail_gains = {0.5, 1.0};
  std::vector<std::uint64_t> detail_cv_seeds = {101, 102};
  // Whether each kept donor's own gain is calibrated (detail gain then 1) so that
  // synthesis at its strength moves the hands as fast as its class's takes
  // (calibrate_donor_gains); false, the default: every donor at 1. A measured variant: it
  // brings the hands at strengths 0 and 1 within 15 % of the class means for walk and wave
  // but breaks the wave's monotone hand speed over -0.5 .. 1.5
  // (docs/design/expressive-synthesis.md).
  bool calibrate_donor_gains = false;

  // What synthesis plays: Exemplars, one real take per class of the action's takes,
  // blended in strength (MotionModel::exemplars, motion_exemplars.h), where every class
  // has at least 3 takes (else as Keyframes: the medoid of one or two takes that
  // disagree can run against the class means); Keyframes, the
  // regressor's motion vector through its keyframes with the tempo and the detail (the
  // paper's synthesis, a measured variant: it averages the takes' cycles and sway away,
  // docs/design/expressive-synthesis.md). The keyframes, tempo and detail are trained
  // either way (they rank, and time what lies beyond the exemplars).
  enum class Synthesis { Keyframes, Exemplars };
  Synthesis synthesis = Synthesis::Exemplars;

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
  // `times`, when given, receives the seconds spent on PCA + ranker and on the regressor,
  // and the held-out expressiveness the detail's cross-validation measured on its first
  // split (cross_validated_detail_gain, of the synthesis `synthesis` says; empty where it
  // did not run: one take per class, or a single detail gain).
  struct Times {
    double ranker = 0.0, regressor = 0.0;
    std::optional<Expressiveness> heldout;
  };
  MotionModel train(const std::vector<Take>& takes, const std::vector<Matrix>& features,
                    const EmotionScale& scale, const std::string& action,
                    const std::vector<int>& ranker_takes, const std::string& ranker_scope,
                    Times* times = nullptr) const;
};

// Global or PerActionZScore for a pooled ranker on the `selected` takes: whichever orders
// more pairs leaving one of their actions out at a time (Global on ties and when fewer than
// two actions have ordered pairs). trainer.ranker_scaling is ignored; `accuracy`, when
// given, receives the two accuracies (NaN when not measurable).
RankerScaling choose_ranker_scaling(const std::vector<Take>& takes, const std::vector<Matrix>& features,
                                    const EmotionScale& scale, const MotionModelTrainer& trainer,
                                    const std::vector<int>& selected, std::pair<double, double>* accuracy = nullptr);

}  // namespace emotune::motion
