#include "emotune/motion/motion_response.h"

#include <algorithm>

#include "emotune/core/metrics.h"
#include "emotune/motion/motion_metrics.h"

namespace emotune::motion {

StrengthResponse strength_response(const MotionModel& model) {
  StrengthResponse r;
  r.speed_limit = 1.2 * model.max_joint_speed;
  for (int step = 0; step <= 20; ++step) {
    const double s = kMinStrength + step * 0.1;
    Motion m = model.synthesize(s);
    m.positions *= model.metres_per_unit;  // metres from here on
    r.finite = r.finite && m.positions.allFinite();
    const Matrix speeds = joint_speeds(m);
    r.strengths.push_back(s);
    r.wrist_speed.push_back(mean_wrist_speed(m));
    r.duration.push_back(m.duration());
    if (speeds.size() > 0) r.peak_joint_speed = std::max(r.peak_joint_speed, speeds.maxCoeff());
    const Matrix lengths = bone_lengths(m);
    for (int j = 0; j < m.joint_count(); ++j) {
      if (!model.rigid[j] || model.bone_lengths[j] <= 0) continue;
      const double error = ((lengths.col(j).array() - model.bone_lengths[j]).abs().maxCoeff()) / model.bone_lengths[j];
      r.worst_bone_error = std::max(r.worst_bone_error, error);
    }
  }
  r.rho_wrist_speed = emotune::spearman_rho(r.strengths, r.wrist_speed);
  r.rho_duration = emotune::spearman_rho(r.strengths, r.duration);
  return r;
}

}  // namespace emotune::motion
