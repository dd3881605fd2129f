#include "emotune/motion/reference_pose.h"

#include <algorithm>
#include <cmath>
#include <vector>

namespace emotune::motion {

namespace {
constexpr double kRestDegrees = 0.01;
constexpr double kJumpOverTypical = 3.0;
constexpr double kMinJumpMetres = 0.05;

// The largest change of any joint's position relative to the ROOT from frame f to f + 1.
double pose_change(const Eigen::MatrixXd& positions, Eigen::Index f) {
  double largest = 0.0;
  for (Eigen::Index j = 1; j < positions.cols() / 3; ++j) {
    const Eigen::Vector3d a = positions.block<1, 3>(f, 3 * j) - positions.block<1, 3>(f, 0);
    const Eigen::Vector3d b = positions.block<1, 3>(f + 1, 3 * j) - positions.block<1, 3>(f + 1, 0);
    largest = std::max(largest, (b - a).norm());
  }
  return largest;
}
}  // namespace

bool starts_with_reference_pose(const BvhFile& bvh, const Eigen::MatrixXd& positions, double metres_per_unit) {
  const Eigen::Index n = bvh.channels.rows();
  if (n < 3 || positions.rows() != n) return false;
  double first = 0.0, second = 0.0;  // largest |rotation| below the ROOT in frames 1 and 2
  const std::vector<int> starts = bvh.skeleton.channel_starts();
  for (int j = 1; j < bvh.skeleton.joint_count(); ++j)
    for (std::size_t k = 0; k < bvh.skeleton.joints[j].channels.size(); ++k) {
      if (!is_rotation(bvh.skeleton.joints[j].channels[k])) continue;
      first = std::max(first, std::abs(bvh.channels(0, starts[j] + static_cast<int>(k))));
      second = std::max(second, std::abs(bvh.channels(1, starts[j] + static_cast<int>(k))));
    }
  if (!(first <= kRestDegrees) || !(second > kRestDegrees)) return false;
  std::vector<double> later;
  for (Eigen::Index f = 1; f + 1 < n; ++f) later.push_back(pose_change(positions, f));
  const std::size_t at = std::min(later.size() - 1, static_cast<std::size_t>(0.95 * later.size()));
  std::nth_element(later.begin(), later.begin() + static_cast<std::ptrdiff_t>(at), later.end());
  const double jump = pose_change(positions, 0);
  return jump > kJumpOverTypical * later[at] && jump * metres_per_unit > kMinJumpMetres;
}

}  // namespace emotune::motion
