#include "emotune/motion/normalization.h"

#include <algorithm>
#include <cmath>
#include <map>
#include <string>

namespace emotune::motion {

namespace {

// The name with its left/right marker replaced by a placeholder, and which side it is
// (+1 left, -1 right, 0 none).
std::pair<std::string, int> side_of(const std::string& name) {
  static const std::vector<std::pair<std::string, std::string>> markers = {
      {"_L", "_R"}, {"_l", "_r"}, {"Left", "Right"}, {"left", "right"}, {".L", ".R"}};
  for (const auto& [l, r] : markers) {
    for (int side : {+1, -1}) {
      const std::string& m = side > 0 ? l : r;
      const std::size_t at = name.find(m);
      if (at != std::string::npos) return {name.substr(0, at) + "#" + name.substr(at + m.size()), side};
    }
  }
  if (name.size() > 1 && (name[0] == 'L' || name[0] == 'R') && std::isupper(static_cast<unsigned char>(name[1])))
    return {"#" + name.substr(1), name[0] == 'L' ? +1 : -1};
  return {name, 0};
}

}  // namespace

std::vector<std::pair<int, int>> left_right_pairs(const Skeleton& skeleton) {
  // Right-side joints by their side-free name: one pass each way, not every pair of joints
  // (skeletons of thousands of joints).
  std::multimap<std::string, int> rights;
  for (int b = 0; b < skeleton.joint_count(); ++b) {
    auto [key, side] = side_of(skeleton.joints[b].name);
    if (side < 0) rights.emplace(std::move(key), b);
  }
  std::vector<std::pair<int, int>> pairs;
  for (int a = 0; a < skeleton.joint_count(); ++a) {
    const auto [key, side] = side_of(skeleton.joints[a].name);
    if (side <= 0) continue;
    for (auto [it, end] = rights.equal_range(key); it != end; ++it) pairs.emplace_back(a, it->second);
  }
  std::vector<int> depth(skeleton.joint_count(), 0);  // parents come first
  for (int j = 0; j < skeleton.joint_count(); ++j)
    if (skeleton.joints[j].parent >= 0) depth[j] = depth[skeleton.joints[j].parent] + 1;
  std::stable_sort(pairs.begin(), pairs.end(), [&](const auto& x, const auto& y) { return depth[x.first] < depth[y.first]; });
  return pairs;
}

Motion rescaled(const Motion& motion, double metres_per_unit) {
  Motion out = motion;
  const double factor = motion.metres_per_unit / metres_per_unit;
  out.positions *= factor;
  for (auto& joint : out.skeleton.joints) {
    joint.offset *= factor;
    for (auto& e : joint.end_sites) e *= factor;
  }
  out.metres_per_unit = metres_per_unit;
  return out;
}

Motion normalized(const Motion& motion) {
  Motion out = rescaled(motion, 1.0);
  if (out.frame_count() == 0) return out;
  const Eigen::Vector3d root = out.position(0, moving_root(out));
  double yaw = 0.0;  // rotation about +Y that turns the right->left vector onto +X
  const auto pairs = left_right_pairs(out.skeleton);
  // The first pair that is apart (CMU's LHipJoint and RHipJoint sit on the root).
  for (const auto& [left, right] : pairs) {
    // Averaged over the first second: the hips sway by several degrees within a gait cycle.
    Eigen::Vector3d lateral = Eigen::Vector3d::Zero();
    const int frames = std::max(1, std::min(out.frame_count(), static_cast<int>(std::lround(out.frame_rate))));
    for (int f = 0; f < frames; ++f) lateral += out.position(f, left) - out.position(f, right);
    if (std::hypot(lateral.x(), lateral.z()) > 1e-9) {
      yaw = std::atan2(lateral.z(), lateral.x());
      break;
    }
  }
  // Rotating by +yaw about Y maps (cos yaw, -, sin yaw) onto +X: x' = c x + s z, z' = -s x + c z.
  const double c = std::cos(yaw), s = std::sin(yaw);
  for (int f = 0; f < out.frame_count(); ++f) {
    for (int j = 0; j < out.joint_count(); ++j) {
      const double x = out.positions(f, 3 * j) - root.x();
      const double z = out.positions(f, 3 * j + 2) - root.z();
      out.positions(f, 3 * j) = c * x + s * z;
      out.positions(f, 3 * j + 2) = -s * x + c * z;
    }
  }
  return out;
}

}  // namespace emotune::motion
