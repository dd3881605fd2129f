#include "emotune/motion/kinematics.h"

#include <cmath>
#include <stdexcept>

#include <Eigen/Geometry>

namespace emotune::motion {

namespace {

constexpr double kPi = 3.14159265358979323846;
constexpr double kDegrees = 180.0 / kPi;

Eigen::Matrix3d axis_rotation(int axis, double radians) {
  return Eigen::AngleAxisd(radians, Eigen::Vector3d::Unit(axis)).toRotationMatrix();
}

double wrap_near(double angle, double reference) {  // angle + 2 pi k closest to reference
  return angle - 2.0 * kPi * std::round((angle - reference) / (2.0 * kPi));
}

// The rotation axes of a joint in channel order; empty when it has no rotation channel.
std::vector<int> rotation_axes(const Joint& joint) {
  std::vector<int> axes;
  for (Channel c : joint.channels)
    if (is_rotation(c)) axes.push_back(channel_axis(c));
  return axes;
}

}  // namespace

Eigen::Vector3d euler_angles(const Eigen::Matrix3d& R, int a0, int a1, int a2) {
  const Eigen::Vector3d e = R.eulerAngles(a0, a1, a2);
  // The other solution of a Tait-Bryan decomposition: (e0 + pi, pi - e1, e2 + pi).
  Eigen::Vector3d other(e[0] + kPi, kPi - e[1], e[2] + kPi);
  for (int i = 0; i < 3; ++i) other[i] = wrap_near(other[i], 0.0);
  return other.cwiseAbs().maxCoeff() < e.cwiseAbs().maxCoeff() ? other : e;
}

Eigen::MatrixXd forward_kinematics(const Skeleton& skeleton, const Eigen::MatrixXd& channels) {
  const int J = skeleton.joint_count();
  const std::vector<int> starts = skeleton.channel_starts();
  Eigen::MatrixXd positions(channels.rows(), 3 * J);
  std::vector<Eigen::Matrix3d> world_rotation(J);
  std::vector<Eigen::Vector3d> world_position(J);
  for (Eigen::Index f = 0; f < channels.rows(); ++f) {
    for (int j = 0; j < J; ++j) {
      const Joint& joint = skeleton.joints[j];
      Eigen::Vector3d t = joint.offset;
      Eigen::Matrix3d R = Eigen::Matrix3d::Identity();
      for (std::size_t k = 0; k < joint.channels.size(); ++k) {
        const Channel c = joint.channels[k];
        const double v = channels(f, starts[j] + static_cast<int>(k));
        if (is_rotation(c))
          R = R * axis_rotation(channel_axis(c), v / kDegrees);
        else
          t[channel_axis(c)] = v;
      }
      if (joint.parent < 0) {
        world_rotation[j] = R;
        world_position[j] = t;
      } else {
        world_rotation[j] = world_rotation[joint.parent] * R;
        world_position[j] = world_position[joint.parent] + world_rotation[joint.parent] * t;
      }
      positions.block<1, 3>(f, 3 * j) = world_position[j].transpose();
    }
  }
  return positions;
}

Eigen::MatrixXd solve_channels(const Skeleton& skeleton, const Eigen::MatrixXd& positions) {
  const int J = skeleton.joint_count();
  if (positions.cols() != 3 * J) throw InvalidArgument("solve_channels: positions need 3 columns per joint");
  std::vector<std::vector<int>> children(J), axes(J);
  for (int j = 0; j < J; ++j) {
    if (skeleton.joints[j].parent >= 0) children[skeleton.joints[j].parent].push_back(j);
    axes[j] = rotation_axes(skeleton.joints[j]);
    const auto& a = axes[j];
    if (!a.empty() && (a.size() != 3 || a[0] == a[1] || a[1] == a[2] || a[0] == a[2]))
      throw InvalidArgument("solve_channels: joint '" + skeleton.joints[j].name +
                                  "' needs three distinct rotation axes (or none) to be written");
  }
  // A child enters its parent's rotation fit only when its observed bone length stays
  // within 5 % of its offset in every frame; others (free translations) never do, so a
  // joint's fit does not switch on and off during the motion.
  std::vector<bool> fitted(J, false);
  for (int c = 0; c < J; ++c) {
    const int parent = skeleton.joints[c].parent;
    const double rest_length = skeleton.joints[c].offset.norm();
    if (parent < 0 || rest_length < 1e-9) continue;
    const Eigen::VectorXd length =
        (positions.middleCols<3>(3 * c) - positions.middleCols<3>(3 * parent)).rowwise().norm();
    fitted[c] = ((length.array() - rest_length).abs() <= 0.05 * rest_length).all();
  }
  const std::vector<int> starts = skeleton.channel_starts();
  Eigen::MatrixXd channels(positions.rows(), skeleton.channel_count());
  std::vector<Eigen::Matrix3d> world_rotation(J);
  std::vector<Eigen::Vector3d> previous_angles(J, Eigen::Vector3d::Zero());

  for (Eigen::Index f = 0; f < positions.rows(); ++f) {
    auto p = [&](int j) { return Eigen::Vector3d(positions.block<1, 3>(f, 3 * j).transpose()); };
    for (int j = 0; j < J; ++j) {
      const Joint& joint = skeleton.joints[j];
      const Eigen::Matrix3d parent_rotation =
          joint.parent < 0 ? Eigen::Matrix3d::Identity() : world_rotation[joint.parent];
      // Rest offsets of the rigid children and where they are observed, in the parent frame.
      std::vector<Eigen::Vector3d> rest, seen;
      for (int c : children[j]) {
        if (!fitted[c]) continue;
        rest.push_back(skeleton.joints[c].offset);
        seen.push_back(parent_rotation.transpose() * (p(c) - p(j)));
      }
      bool spread = false;  // do the rest offsets span more than a line?
      for (std::size_t a = 1; a < rest.size() && !spread; ++a)
        spread = rest[0].normalized().cross(rest[a].normalized()).norm() > 1e-3;
      Eigen::Matrix3d local = Eigen::Matrix3d::Identity();
      if (axes[j].empty()) {
        local.setIdentity();  // a joint without rotation channels cannot turn
      } else if (spread) {
        Eigen::Matrix3Xd src(3, rest.size() + 1), dst(3, rest.size() + 1);
        src.col(0).setZero();
        dst.col(0).setZero();
        for (std::size_t a = 0; a < rest.size(); ++a) {
          src.col(a + 1) = rest[a];
          dst.col(a + 1) = seen[a].normalized() * rest[a].norm();
        }
        local = Eigen::umeyama(src, dst, false).topLeftCorner<3, 3>();
      } else if (!rest.empty()) {
        local = Eigen::Quaterniond::FromTwoVectors(rest[0], seen[0]).toRotationMatrix();
      }
      world_rotation[j] = parent_rotation * local;

      const Eigen::Vector3d translation =
          joint.parent < 0 ? p(j) : Eigen::Vector3d(parent_rotation.transpose() * (p(j) - p(joint.parent)));
      Eigen::Vector3d angles = Eigen::Vector3d::Zero();
      if (!axes[j].empty()) {
        const Eigen::Vector3d e = euler_angles(local, axes[j][0], axes[j][1], axes[j][2]);
        Eigen::Vector3d other(e[0] + kPi, kPi - e[1], e[2] + kPi);
        if (f == 0) {
          angles = e;
        } else {  // stay continuous: the solution nearest the previous frame, unwrapped
          Eigen::Vector3d a = e, b = other;
          for (int i = 0; i < 3; ++i) {
            a[i] = wrap_near(a[i], previous_angles[j][i]);
            b[i] = wrap_near(b[i], previous_angles[j][i]);
          }
          angles = (a - previous_angles[j]).norm() <= (b - previous_angles[j]).norm() ? a : b;
        }
        previous_angles[j] = angles;
      }
      int rotation_index = 0;
      for (std::size_t k = 0; k < joint.channels.size(); ++k) {
        const Channel c = joint.channels[k];
        channels(f, starts[j] + static_cast<int>(k)) =
            is_rotation(c) ? angles[rotation_index++] * kDegrees : translation[channel_axis(c)];
      }
    }
  }
  return channels;
}

}  // namespace emotune::motion
