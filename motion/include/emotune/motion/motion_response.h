#pragma once
// How a model's synthesis responds to strength over the range a user can ask for: wrist
// speed and duration against strength, bones, peak joint speed; and how expressive it is
// against the takes of the classes it should reproduce. Used by the trainer (the tempo's
// choice, the held-out warning) and by the evaluation.
// Thread safety: functions of their arguments; safe from many threads at once.
#include <string>
#include <vector>

#include "emotune/motion/emotion_scale.h"
#include "emotune/motion/motion_dataset.h"
#include "emotune/motion/motion_metrics.h"
#include "emotune/motion/motion_model.h"

namespace emotune::motion {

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

StrengthResponse strength_response(const MotionModel& model);

// How expressive a model's synthesis is: at strengths 0 and 1, each quantity of
// motion_metrics (group speeds, duration, hand cycles) of the synthesized motion against
// the mean of the same quantity over the reference takes of the class it should reproduce
// (the action's neutral takes at 0, its strongest class's at 1). The goal: every ratio
// within 1 +- kExpressivenessTolerance, and each quantity monotone in strength between
// 0 and 1 (steps of 0.1).
inline constexpr double kExpressivenessTolerance = 0.15;
// A step against the direction from 0 to 1 smaller than this share of that change (or of
// the quantity at 0, when it barely changes) still counts as monotone: the noise of a
// frame count or a half cycle.
inline constexpr double kMonotoneSlack = 0.05;
struct ExpressivenessAt {
  double strength = 0.0;
  MotionMetrics synthesized, class_mean;
  int class_takes = 0;
  double ratio(int quantity) const;       // synthesized / class mean (NaN when either is NaN or the mean 0)
  bool within_goal(int quantity) const;   // |ratio - 1| <= tolerance (a NaN quantity of both passes)
};
struct Expressiveness {
  std::string action, emotion;
  ExpressivenessAt at[2];                 // strengths 0 and 1
  bool monotone[kExpressivenessQuantities] = {};
  bool meets_goal() const;                // every ratio within the goal and every quantity monotone
};

// `model` synthesized at 0 and 1 (and between, for monotony) against the class means over
// those of `reference` that are takes of model.action on `scale`. Throws InvalidArgument
// when `reference` has no neutral or no strongest-class take of the action.
Expressiveness expressiveness(const MotionModel& model, const std::vector<Take>& reference, const EmotionScale& scale);

}  // namespace emotune::motion
