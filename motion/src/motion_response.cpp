#include "emotune/motion/motion_response.h"

#include <algorithm>
#include <cmath>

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

double ExpressivenessAt::ratio(int quantity) const {
  const double mean = expressiveness_quantity(class_mean, quantity);
  return mean != 0.0 ? expressiveness_quantity(synthesized, quantity) / mean : NAN;
}

bool ExpressivenessAt::within_goal(int quantity) const {
  if (std::isnan(expressiveness_quantity(class_mean, quantity)) &&
      std::isnan(expressiveness_quantity(synthesized, quantity)))
    return true;  // a group the skeleton lacks
  return std::abs(ratio(quantity) - 1.0) <= kExpressivenessTolerance;
}

bool Expressiveness::meets_goal() const {
  for (int q = 0; q < kExpressivenessQuantities; ++q)
    if (!monotone[q] || !at[0].within_goal(q) || !at[1].within_goal(q)) return false;
  return true;
}

Expressiveness expressiveness(const MotionModel& model, const std::vector<Take>& reference, const EmotionScale& scale) {
  Expressiveness e;
  e.action = model.action;
  e.emotion = model.emotion;
  std::vector<MotionMetrics> classes[2];
  for (const Take& t : reference) {
    if (t.action != model.action) continue;
    const int k = t.style == scale.neutral ? 0 : t.style == scale.strongest() ? 1 : -1;
    if (k >= 0) classes[k].push_back(motion_metrics(t.motion));
  }
  if (classes[0].empty() || classes[1].empty())
    throw InvalidArgument("action '" + model.action + "': no '" + scale.neutral + "' or no '" + scale.strongest() +
                          "' take to measure the " + scale.name + " model against");
  constexpr int kSteps = 10;
  std::vector<MotionMetrics> along(kSteps + 1);
  for (int step = 0; step <= kSteps; ++step) along[step] = motion_metrics(model.synthesize(step / double(kSteps)));
  for (int k = 0; k < 2; ++k) {
    e.at[k].strength = k;
    e.at[k].synthesized = along[k * kSteps];
    e.at[k].class_mean = mean_metrics(classes[k]);
    e.at[k].class_takes = static_cast<int>(classes[k].size());
  }
  for (int q = 0; q < kExpressivenessQuantities; ++q) {
    const double first = expressiveness_quantity(along.front(), q), last = expressiveness_quantity(along.back(), q);
    if (std::isnan(first) || std::isnan(last)) {
      e.monotone[q] = std::isnan(expressiveness_quantity(e.at[0].class_mean, q));
      continue;
    }
    const double direction = last >= first ? 1.0 : -1.0;
    const double slack = kMonotoneSlack * std::max(std::abs(last - first), kMonotoneSlack * std::abs(first));
    // hand cycles come in halves: a half cycle back is a step of the count, not a reversal
    const double allowed = q == 5 ? std::max(slack, 0.5) : slack;
    e.monotone[q] = true;
    for (int step = 1; step <= kSteps; ++step)
      if (direction * (expressiveness_quantity(along[step], q) - expressiveness_quantity(along[step - 1], q)) < -allowed)
        e.monotone[q] = false;
  }
  return e;
}

}  // namespace emotune::motion
