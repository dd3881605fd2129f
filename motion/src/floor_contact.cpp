#include "emotune/motion/floor_contact.h"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <limits>
#include <string>

namespace emotune::motion {

namespace {
Eigen::Vector3d at(const Matrix& p, Eigen::Index f, int j) { return p.block<1, 3>(f, 3 * j).transpose(); }
void put(Matrix& p, Eigen::Index f, int j, const Eigen::Vector3d& v) { p.block<1, 3>(f, 3 * j) = v.transpose(); }
}  // namespace

std::vector<Leg> find_legs(const Skeleton& skeleton) {
  std::vector<Leg> legs;
  for (int j = 0; j < skeleton.joint_count(); ++j) {
    std::string name = skeleton.joints[j].name;
    std::transform(name.begin(), name.end(), name.begin(), [](unsigned char c) { return std::tolower(c); });
    if (name.find("toe") == std::string::npos) continue;
    // The first toe joint of a chain (Mixamo's LeftToe_End hangs below LeftToeBase).
    const int parent = skeleton.joints[j].parent;
    std::string parent_name = parent >= 0 ? skeleton.joints[parent].name : "";
    std::transform(parent_name.begin(), parent_name.end(), parent_name.begin(), [](unsigned char c) { return std::tolower(c); });
    if (parent_name.find("toe") != std::string::npos) continue;
    Leg leg;
    leg.toe = j;
    leg.ankle = skeleton.joints[j].parent;
    leg.knee = leg.ankle >= 0 ? skeleton.joints[leg.ankle].parent : -1;
    leg.hip = leg.knee >= 0 ? skeleton.joints[leg.knee].parent : -1;
    if (leg.hip >= 0) legs.push_back(leg);
  }
  return legs;
}

double lowest_foot_height(const Matrix& positions, const std::vector<Leg>& legs) {
  double lowest = std::numeric_limits<double>::infinity();
  if (positions.rows() == 0) return lowest;
  for (const Leg& leg : legs)
    lowest = std::min({lowest, positions.col(3 * leg.ankle + 1).minCoeff(), positions.col(3 * leg.toe + 1).minCoeff()});
  return lowest;
}

Eigen::Vector3d reach_ankle(Matrix& positions, Eigen::Index f, const Leg& leg, const Eigen::Vector3d& ankle_target,
                            const Eigen::Vector3d& foot) {
  const Eigen::Vector3d hip = at(positions, f, leg.hip), knee = at(positions, f, leg.knee);
  const Eigen::Vector3d ankle = at(positions, f, leg.ankle), toe = at(positions, f, leg.toe);
  const double thigh = (knee - hip).norm(), shin = (ankle - knee).norm();
  Eigen::Vector3d target = ankle_target;
  double reach = (target - hip).norm();
  if (!(reach > 1e-9)) return ankle;
  const double longest = (thigh + shin) * (1 - 1e-9), shortest = std::abs(thigh - shin) * (1 + 1e-9);
  if (reach > longest || reach < shortest) {  // keep the part of the move the leg can make
    target = hip + (target - hip) * (std::clamp(reach, shortest, longest) / reach);
    reach = (target - hip).norm();
  }
  const Eigen::Vector3d axis = (target - hip) / reach;
  Eigen::Vector3d bend = (knee - hip) - (knee - hip).dot(axis) * axis;
  if (bend.norm() < 1e-6 * thigh) bend = (toe - ankle) - (toe - ankle).dot(axis) * axis;  // a straight leg bends forward
  if (bend.norm() < 1e-12) bend = axis.unitOrthogonal();
  bend.normalize();
  // The knee on the circle where a thigh from the hip meets a shin from the ankle.
  const double along = (thigh * thigh - shin * shin + reach * reach) / (2 * reach);
  const double out = std::sqrt(std::max(thigh * thigh - along * along, 0.0));
  put(positions, f, leg.knee, hip + along * axis + out * bend);
  put(positions, f, leg.toe, target + foot);
  put(positions, f, leg.ankle, target);
  return target;
}

void keep_feet_above_floor(Matrix& positions, const std::vector<Leg>& legs, double floor) {
  if (!std::isfinite(floor)) return;
  for (const Leg& leg : legs)
    for (Eigen::Index f = 0; f < positions.rows(); ++f) {
      const double depth = floor - std::min(positions(f, 3 * leg.ankle + 1), positions(f, 3 * leg.toe + 1));
      if (!(depth > 0)) continue;
      const Eigen::Vector3d ankle = at(positions, f, leg.ankle);
      reach_ankle(positions, f, leg, ankle + Eigen::Vector3d(0, depth, 0), at(positions, f, leg.toe) - ankle);
    }
}

}  // namespace emotune::motion
