#include "emotune/motion/motion.h"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <stdexcept>

#include "emotune/motion/bvh.h"
#include "emotune/motion/kinematics.h"
#include "emotune/motion/motion_csv.h"
#include "emotune/motion/ptd.h"

namespace emotune::motion {

namespace {
std::string lower_extension(const std::string& path) {
  std::string ext = std::filesystem::path(path).extension().string();
  std::transform(ext.begin(), ext.end(), ext.begin(), [](unsigned char c) { return std::tolower(c); });
  return ext;
}
}  // namespace

double Motion::duration() const {
  return frame_count() > 1 ? (frame_count() - 1) / frame_rate : 0.0;
}

Motion load_motion(const std::string& path) {
  const std::string ext = lower_extension(path);
  if (ext == ".ptd") return read_ptd(path);
  if (ext != ".bvh") throw std::runtime_error(path + ": unknown motion format '" + ext + "' (expected .bvh or .ptd)");
  return motion_from_bvh(read_bvh(path));
}

Motion motion_from_bvh(const BvhFile& bvh) {
  Motion m;
  m.positions = forward_kinematics(bvh.skeleton, bvh.channels);
  m.skeleton = bvh.skeleton;
  // Frame times are written with few digits (0.0333333): a rate within 0.01 % of a whole
  // number is that number.
  m.frame_rate = 1.0 / bvh.frame_time;
  if (std::abs(m.frame_rate - std::round(m.frame_rate)) < 1e-4 * m.frame_rate) m.frame_rate = std::round(m.frame_rate);
  // BVH carries no unit: a body under 5 units tall in the first frame is in metres,
  // anything taller in centimetres (Bandai-Namco, CMU-style files).
  const Eigen::VectorXd first = m.positions.row(0).transpose();
  double low = first[1], high = first[1];
  for (int j = 0; j < m.joint_count(); ++j) low = std::min(low, first[3 * j + 1]), high = std::max(high, first[3 * j + 1]);
  m.metres_per_unit = high - low < 5.0 ? 1.0 : 0.01;
  return m;
}

void save_motion(const std::string& path, const Motion& motion) {
  const std::string ext = lower_extension(path);
  if (ext == ".csv") return write_csv(path, motion);
  if (ext != ".bvh") throw std::runtime_error(path + ": cannot write '" + ext + "' (expected .bvh or .csv)");
  BvhFile bvh;
  bvh.skeleton = motion.skeleton;
  bvh.channels = solve_channels(motion.skeleton, motion.positions);
  bvh.frame_time = 1.0 / motion.frame_rate;
  write_bvh(path, bvh);
}

Matrix bone_lengths(const Motion& motion) {
  const int J = motion.joint_count();
  Matrix lengths = Matrix::Zero(motion.frame_count(), J);
  for (int j = 0; j < J; ++j) {
    const int parent = motion.skeleton.joints[j].parent;
    if (parent < 0) continue;
    lengths.col(j) = (motion.positions.middleCols<3>(3 * j) - motion.positions.middleCols<3>(3 * parent)).rowwise().norm();
  }
  return lengths;
}

Matrix joint_speeds(const Motion& motion) {
  const int n = motion.frame_count();
  const int J = motion.joint_count();
  if (n < 2) return Matrix(0, J);
  Matrix speeds(n - 1, J);
  for (int j = 0; j < J; ++j) {
    const auto p = motion.positions.middleCols<3>(3 * j);
    speeds.col(j) = (p.bottomRows(n - 1) - p.topRows(n - 1)).rowwise().norm() * motion.frame_rate;
  }
  return speeds;
}

Vector median_bone_lengths(const Motion& motion) {
  const Matrix lengths = bone_lengths(motion);
  Vector median(lengths.cols());
  for (Eigen::Index j = 0; j < lengths.cols(); ++j) {
    std::vector<double> v(lengths.rows());
    for (Eigen::Index f = 0; f < lengths.rows(); ++f) v[f] = lengths(f, j);
    std::nth_element(v.begin(), v.begin() + v.size() / 2, v.end());
    median[j] = v.empty() ? 0.0 : v[v.size() / 2];
  }
  return median;
}

int moving_root(const Motion& motion) {
  for (int j = 0; j < motion.joint_count(); ++j) {
    const auto p = motion.positions.middleCols<3>(3 * j);
    if ((p.colwise().maxCoeff() - p.colwise().minCoeff()).maxCoeff() > 1e-6) return j;
  }
  return 0;
}

std::vector<bool> rigid_bones(const Motion& motion, double tolerance) {
  const Matrix lengths = bone_lengths(motion);
  const int root = moving_root(motion);
  std::vector<bool> rigid(motion.joint_count(), false);
  for (int j = 0; j < motion.joint_count(); ++j) {
    bool below_root = false;  // a strict descendant of the moving root?
    for (int a = motion.skeleton.joints[j].parent; a >= 0 && !below_root; a = motion.skeleton.joints[a].parent)
      below_root = a == root;
    if (!below_root) continue;
    const double mean = lengths.col(j).mean();
    const double spread = lengths.col(j).maxCoeff() - lengths.col(j).minCoeff();
    rigid[j] = spread <= tolerance * std::max(mean, 1e-12);
  }
  return rigid;
}

}  // namespace emotune::motion
