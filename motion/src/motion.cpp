#include "emotune/motion/motion.h"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <stdexcept>

#include "emotune/motion/bvh.h"
#include "emotune/motion/kinematics.h"
#include "emotune/motion/motion_csv.h"
#include "emotune/motion/ptd.h"
#include "emotune/motion/reference_pose.h"

namespace emotune::motion {

namespace {
constexpr double kZeroBoneMetres = 1e-6;

std::string lower_extension(const std::string& path) {
  std::string ext = std::filesystem::path(path).extension().string();
  std::transform(ext.begin(), ext.end(), ext.begin(), [](unsigned char c) { return std::tolower(c); });
  return ext;
}
}  // namespace

double Motion::duration() const {
  return frame_count() > 1 ? (frame_count() - 1) / frame_rate : 0.0;
}

Motion load_motion(const std::string& path, const MotionReadOptions& options, MotionReadReport* report) {
  const std::string ext = lower_extension(path);
  if (ext == ".ptd") {
    // The format fixes the axes (Z up, turned to Y up by the reader) and the unit (inches).
    Motion m = read_ptd(path);
    MotionReadReport r;
    r.units.unit = {"in", "inches", m.metres_per_unit};
    r.units.unit_reason = "inches: the PTD format's unit";
    r.units.up = {2, 1};
    r.units.up_reason = "+Z: the PTD format's up axis";
    if (options.unit) {
      m.metres_per_unit = options.unit->metres;
      r.units.unit = *options.unit, r.unit_given = true, r.units.unit_reason = options.unit->long_name + " (given)";
    }
    if (report) *report = r;
    return m;
  }
  if (ext != ".bvh") throw std::runtime_error(path + ": unknown motion format '" + ext + "' (expected .bvh or .ptd)");
  return motion_from_bvh(read_bvh(path), options, report);
}

Motion motion_from_bvh(const BvhFile& bvh, const MotionReadOptions& options, MotionReadReport* report, int* first_frame) {
  MotionReadReport local;
  MotionReadReport& r = report ? *report : local;
  r = {};
  r.warnings = bvh.warnings;
  Motion m;
  m.positions = forward_kinematics(bvh.skeleton, bvh.channels);
  m.skeleton = bvh.skeleton;
  // Frame times are written with few digits (0.0333333): a rate within 0.01 % of a whole
  // number is that number.
  m.frame_rate = 1.0 / bvh.frame_time;
  if (std::abs(m.frame_rate - std::round(m.frame_rate)) < 1e-4 * m.frame_rate) m.frame_rate = std::round(m.frame_rate);

  r.units = detect_units(bvh.skeleton, m.positions.row(0).transpose());
  if (options.unit) {
    r.units.unit = *options.unit, r.unit_given = true, r.units.unit_unsure = false;
    r.units.unit_reason = r.units.unit.long_name + " (given)";
  }
  if (options.up) {
    r.units.up = *options.up, r.up_given = true, r.units.up_unsure = false;
    r.units.up_reason = up_axis_name(*options.up) + " (given)";
  }
  if (r.units.unit_unsure) r.warnings.push_back("unit unsure: " + r.units.unit_reason + " (--units sets it)");
  if (r.units.up_unsure) r.warnings.push_back("up axis unsure: " + r.units.up_reason + " (--up sets it)");
  m.metres_per_unit = r.units.unit.metres;

  if (!options.keep_first_frame && starts_with_reference_pose(bvh, m.positions, m.metres_per_unit)) {
    r.reference_pose_left_out = true;
    m.positions = Matrix(m.positions.bottomRows(m.positions.rows() - 1));
  }
  if (first_frame) *first_frame = r.reference_pose_left_out ? 1 : 0;

  if (!(r.units.up == UpAxis{1, 1})) {
    const Eigen::Matrix3d R = rotation_to_y_up(r.units.up);
    for (int j = 0; j < m.joint_count(); ++j) {
      m.positions.middleCols<3>(3 * j) = m.positions.middleCols<3>(3 * j) * R.transpose();
      Joint& joint = m.skeleton.joints[j];
      joint.offset = R * joint.offset;
      for (auto& e : joint.end_sites) e = R * e;
    }
  }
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
  std::vector<bool> below_root(motion.joint_count(), false);  // strict descendants (parents come first)
  for (int j = 0; j < motion.joint_count(); ++j) {
    const int parent = motion.skeleton.joints[j].parent;
    below_root[j] = parent >= 0 && (parent == root || below_root[parent]);
    if (!below_root[j]) continue;
    const double mean = lengths.col(j).mean();
    const double spread = lengths.col(j).maxCoeff() - lengths.col(j).minCoeff();
    // A bone of no length (a helper joint at its parent, CMU's LHipJoint) has no direction.
    rigid[j] = mean > kZeroBoneMetres / motion.metres_per_unit && spread <= tolerance * mean;
  }
  return rigid;
}

}  // namespace emotune::motion
