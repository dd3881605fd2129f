#pragma once
// The trainer's model selection (internal to the motion library): the choices
// MotionModelTrainer::train makes by measuring candidates on the action's own takes.
// Thread safety: each function changes only the model it is given; safe from many threads
// on different models.
#include <cstdint>
#include <optional>
#include <vector>

#include "emotune/motion/motion_model_trainer.h"
#include "emotune/motion/motion_response.h"

namespace emotune::motion {

// Registered poses are chosen only when they reproduce the takes' limb speeds better by more
// than this (mean squared log ratio of synthesized to take limb speed).
inline constexpr double kLimbSpeedErrorFloor = 0.01;
// m/s of straight-line travel of the root: the actions that walk or run somewhere.
inline constexpr double kMinTravelSpeedForRegisteredPoses = 0.3;

// The weight decay of `candidates` with the least squared motion-vector error over
// `folds` class-stratified folds (strengths -> vectors), trying every (candidate, fold)
// in parallel.
double cross_validated_weight_decay(const emotune::MlpRegressorTrainer& base, const std::vector<double>& candidates,
                                    int folds, const Vector& strengths, const Matrix& vectors,
                                    const std::vector<int>& levels);

// Mean over `own` of the root's straight-line horizontal travel per second (m/s; metres in).
double mean_travel_speed(const std::vector<Take>& takes, const std::vector<int>& own, int root);

// Mean squared log ratio of the synthesis' limb speed (joints about the root's horizontal
// position) at each own take's strength to the take's.
double limb_speed_error(const MotionModel& model, const Vector& strengths, const std::vector<Take>& takes,
                        const std::vector<int>& own);

// The tempo (target, line, held beyond the training strengths) of `model`, complete but
// for it, from the decodes of the own takes' vectors `own_vectors` at their `strengths`
// (`levels` their class levels); returns how many of (wrist speed, duration) the chosen
// tempo makes change monotonically the data's way.
int fit_tempo(MotionModel& model, const Vector& strengths, const Matrix& own_vectors, const std::vector<Take>& takes,
              const std::vector<int>& own, const std::vector<int>& levels, int neutral, int strongest);

// MotionModelTrainer::detail_gains' choice for the `own` takes of one action: 0 when no
// gain wins by the floor or no halving holds every class in both halves. `heldout`, when
// given, receives the expressiveness of the first halving's model (the first seed's
// training half, its donors' gains calibrated as the written model's) at the chosen gain against that halving's
// test half: the model's figure on takes it did not see; left empty when no halving holds
// every class.
double cross_validated_detail_gain(const MotionModelTrainer& trainer, const MotionModel& model,
                                   const std::vector<Take>& takes, const std::vector<Matrix>& features,
                                   const EmotionScale& scale, const std::vector<int>& own,
                                   std::optional<Expressiveness>* heldout = nullptr);

// Classes with fewer takes get no exemplars: the medoid of one or two takes is one take,
// and where they disagree (bandai1's two walks per emotion: 1.0 and 6.5 s) it can run
// against the class means' direction, which the keyframe blend and its tempo follow
// (anger walk duration rho -0.97 against the data's +, bow and dash wrist |rho| 0.82-0.87).
inline constexpr int kMinTakesPerExemplarClass = 3;

// The exemplars of `model` (complete but for them) from the `selected` takes at their
// `strengths` and class `levels` (motion_exemplars), each take's bones restored to the
// model's lengths (synthesis restores them again, a no-op then); none when a class has
// fewer than kMinTakesPerExemplarClass takes.
MotionExemplars fit_exemplars(const MotionModel& model, const std::vector<Take>& takes,
                              const std::vector<int>& selected, const Vector& strengths,
                              const std::vector<int>& levels);

// Each detail donor's own gain (DetailDonor::gain) such that synthesis at the donor's
// strength moves the hands (motion_metrics.h) nearest `hand_speeds[d]` m/s (the mean of
// the donor's class) in log ratio, among gains 0.5 .. 3 (1 among them). A model without
// hands or detail is left as it is.
void calibrate_donor_gains(MotionModel& model, const std::vector<double>& hand_speeds);

}  // namespace emotune::motion
