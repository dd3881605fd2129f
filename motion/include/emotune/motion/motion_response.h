#pragma once
// How a model's synthesis responds to strength over the range a user can ask for: wrist
// speed and duration against strength, bones, peak joint speed. Used by the trainer (the
// tempo's choice) and by the evaluation.
#include <vector>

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

}  // namespace emotune::motion
