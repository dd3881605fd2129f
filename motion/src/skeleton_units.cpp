#include "emotune/motion/skeleton_units.h"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdio>
#include <string_view>

#include <Eigen/Geometry>

namespace emotune::motion {

namespace {

// Human reference lengths (adult, joint centre to joint centre).
constexpr double kLegMetres = 0.85;     // thigh + shin
constexpr double kHeightMetres = 1.6;   // lowest to highest joint, standing
// Within this factor of the reference the unit is sure (neighbouring candidates differ by
// 1.77 or more, so at most one fits).
constexpr double kSureFactor = 1.3;
// An up direction within this cosine of a coordinate axis (37 degrees) is sure.
constexpr double kSureCosine = 0.8;
// A bone shorter than this fraction of the longest one has no length (CMU's LHipJoint,
// LowerBack, Neck at OFFSET 0 0 0).
constexpr double kZeroBone = 1e-6;

std::string lower(std::string s) {
  std::transform(s.begin(), s.end(), s.begin(), [](unsigned char c) { return std::tolower(c); });
  return s;
}
bool contains(const std::string& s, std::string_view part) { return s.find(part) != std::string::npos; }

Eigen::Vector3d at(const Eigen::VectorXd& pose, int j) { return pose.segment<3>(3 * j); }

struct Body {
  int head = -1;
  std::vector<int> ankles, hips;   // hips[i]: the top of ankles[i]'s thigh
  std::vector<double> leg_lengths;  // thigh + shin of each leg, in file units
};

// Head and legs by name; a leg's two bones are the first two of non-zero length above its
// ankle (zero-length helper joints skipped).
Body find_body(const Skeleton& skeleton, const Eigen::VectorXd& pose) {
  Body body;
  const int J = skeleton.joint_count();
  double longest = 0.0;
  std::vector<double> length(J, 0.0);
  for (int j = 0; j < J; ++j) {
    const int p = skeleton.joints[j].parent;
    if (p >= 0) length[j] = (at(pose, j) - at(pose, p)).norm();
    if (std::isfinite(length[j])) longest = std::max(longest, length[j]);
  }
  auto is_foot = [&](int j) {
    const std::string n = lower(skeleton.joints[j].name);
    return (contains(n, "foot") || contains(n, "ankle")) && !contains(n, "toe") && !contains(n, "end");
  };
  for (int j = 0; j < J; ++j) {
    const std::string n = lower(skeleton.joints[j].name);
    if (body.head < 0 && contains(n, "head") && !contains(n, "end") && !contains(n, "top")) body.head = j;
    const int p = skeleton.joints[j].parent;
    if (!is_foot(j) || (p >= 0 && is_foot(p))) continue;
    double leg = 0.0;
    int bones = 0, joint = j;
    while (bones < 2 && joint >= 0 && skeleton.joints[joint].parent >= 0) {
      if (length[joint] > kZeroBone * longest) leg += length[joint], ++bones;
      joint = skeleton.joints[joint].parent;
    }
    if (bones < 2 || !std::isfinite(leg)) continue;
    body.ankles.push_back(j);
    body.hips.push_back(joint);
    body.leg_lengths.push_back(leg);
  }
  return body;
}

Eigen::Vector3d mean_of(const Eigen::VectorXd& pose, const std::vector<int>& joints) {
  Eigen::Vector3d sum = Eigen::Vector3d::Zero();
  for (int j : joints) sum += at(pose, j);
  return sum / std::max<std::size_t>(joints.size(), 1);
}

std::string format(const char* pattern, double a, double b = 0.0) {
  char buffer[160];
  std::snprintf(buffer, sizeof buffer, pattern, a, b);
  return buffer;
}

}  // namespace

const std::vector<LengthUnit>& length_units() {
  static const std::vector<LengthUnit> units = {
      {"m", "metres", 1.0},
      {"dm", "decimetres", 0.1},
      {"asf", "ASF units (CMU conversions, 1/0.45 inch)", 0.0254 / 0.45},
      {"in", "inches", 0.0254},
      {"cm", "centimetres", 0.01},
      {"mm", "millimetres", 0.001},
  };
  return units;
}

bool parse_length_unit(const std::string& text, LengthUnit* out) {
  std::string t = lower(text);
  if (t == "inch" || t == "inches") t = "in";
  for (const auto& u : length_units())
    if (u.name == t) return *out = u, true;
  char* end = nullptr;
  const double metres = std::strtod(text.c_str(), &end);
  if (text.empty() || end != text.c_str() + text.size() || !std::isfinite(metres) || metres <= 0) return false;
  *out = {text, text + " metres per unit", metres};
  return true;
}

bool parse_up_axis(const std::string& text, UpAxis* out) {
  std::string t = lower(text);
  int sign = 1;
  if (!t.empty() && (t[0] == '+' || t[0] == '-')) sign = t[0] == '-' ? -1 : 1, t.erase(0, 1);
  if (t.size() != 1 || t[0] < 'x' || t[0] > 'z') return false;
  *out = {t[0] - 'x', sign};
  return true;
}

std::string up_axis_name(UpAxis up) { return std::string(up.sign < 0 ? "-" : "+") + char('X' + up.axis); }

Eigen::Matrix3d rotation_to_y_up(UpAxis up) {
  const Eigen::Vector3d from = up.sign * Eigen::Vector3d::Unit(up.axis);
  Eigen::Matrix3d R = Eigen::Quaterniond::FromTwoVectors(from, Eigen::Vector3d::UnitY()).toRotationMatrix();
  if (up == UpAxis{1, -1}) R = Eigen::Vector3d(1, -1, -1).asDiagonal();  // half turn about X
  return R.array().round().matrix();  // exact 0 / +-1 entries
}

Eigen::MatrixX3d rest_pose(const Skeleton& skeleton) {
  Eigen::MatrixX3d rest(skeleton.joint_count(), 3);
  for (int j = 0; j < skeleton.joint_count(); ++j) {
    const int p = skeleton.joints[j].parent;
    rest.row(j) = skeleton.joints[j].offset.transpose() + (p >= 0 ? Eigen::RowVector3d(rest.row(p)) : Eigen::RowVector3d::Zero());
  }
  return rest;
}

SkeletonUnits detect_units(const Skeleton& skeleton, const Eigen::VectorXd& pose) {
  SkeletonUnits result;
  const Body body = find_body(skeleton, pose);
  const Eigen::MatrixXd rest_columns = rest_pose(skeleton).transpose();  // 3 x J
  const Eigen::VectorXd rest = Eigen::Map<const Eigen::VectorXd>(rest_columns.data(), rest_columns.size());

  // Up axis.
  const bool have_body = body.head >= 0 && !body.ankles.empty();
  std::string source;
  Eigen::Vector3d up = Eigen::Vector3d::UnitY();
  if (have_body) {
    auto direction = [&](const Eigen::VectorXd& p, bool* upright) {
      const Eigen::Vector3d feet = mean_of(p, body.ankles), hips = mean_of(p, body.hips), head = at(p, body.head);
      const Eigen::Vector3d legs = hips - feet, spine = head - hips;
      *upright = legs.norm() > 0 && spine.norm() > 0 && legs.normalized().dot(spine.normalized()) > kSureCosine;
      return Eigen::Vector3d(head - feet);
    };
    bool upright = false;
    up = direction(rest, &upright);
    source = "the rest pose";
    if (!upright) {
      up = direction(pose, &upright);
      source = "frame 1 (the rest pose does not stand upright)";
    }
  }
  if (!have_body || !(up.norm() > 0) || !up.allFinite()) {
    result.up = {1, 1};
    result.up_unsure = true;
    result.up_reason = "+Y assumed: no joints named like a head and feet to measure from";
  } else {
    Eigen::Index axis = 0;
    const Eigen::Vector3d unit = up.normalized();
    unit.cwiseAbs().maxCoeff(&axis);
    result.up = {static_cast<int>(axis), unit[axis] < 0 ? -1 : 1};
    result.up_unsure = std::abs(unit[axis]) < kSureCosine;
    result.up_reason = up_axis_name(result.up) + ": feet to '" + skeleton.joints[body.head].name + "' in " + source +
                       format(" is %.0f degrees from it", std::acos(std::min(1.0, std::abs(unit[axis]))) * 180 / M_PI);
  }

  // Unit.
  double measured = 0.0, reference = kLegMetres;
  std::string what;
  if (!body.leg_lengths.empty()) {
    for (double l : body.leg_lengths) measured += l / body.leg_lengths.size();
    what = "leg (thigh + shin of '" + skeleton.joints[body.ankles[0]].name + "')";
  } else {
    const Eigen::Matrix3d R = rotation_to_y_up(result.up);
    double low = INFINITY, high = -INFINITY;
    for (int j = 0; j < skeleton.joint_count(); ++j) {
      const double y = (R * at(pose, j)).y();
      if (std::isfinite(y)) low = std::min(low, y), high = std::max(high, y);
    }
    measured = high - low;
    reference = kHeightMetres;
    what = "height along " + up_axis_name(result.up) + " in frame 1 (no joints named like feet)";
  }
  if (!(measured > 0) || !std::isfinite(measured)) {
    result.unit = length_units()[4];  // centimetres, the most common
    result.unit_unsure = true;
    result.unit_reason = "centimetres assumed: the skeleton has no measurable size";
    return result;
  }
  double best_error = INFINITY;
  for (const auto& u : length_units()) {
    const double error = std::abs(std::log(measured * u.metres / reference));
    if (error < best_error) best_error = error, result.unit = u;
  }
  result.unit_unsure = best_error > std::log(kSureFactor);
  result.unit_reason = what + format(" is %.4g units: %.2f m", measured, measured * result.unit.metres) + " in " +
                       result.unit.long_name + format(" (a human's is about %.2f m)", reference);
  return result;
}

}  // namespace emotune::motion
