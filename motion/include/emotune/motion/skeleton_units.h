#pragma once
// The length unit and the up axis of a skeleton, decided from its proportions. BVH files
// carry neither: metres, decimetres, centimetres, millimetres, inches and the ASF units of
// CMU conversions (1/0.45 inch, about 5.64 cm) are all in use, with Y or Z up.
//
// Unit: the legs' thigh + shin length (the two bones of non-zero length above each joint
// named like an ankle, "foot" or "ankle"; a human's is about 0.85 m) in frame 0's pose
// (bone lengths do not depend on the pose), or without named feet the body's height
// along the up axis (about 1.6 m between the lowest and the highest joint). The unit is
// the candidate that puts that length nearest the human value; unsure when it is still
// off by more than 30 % (a child, a giant, a non-human rig).
// Up axis: the direction from the feet (mean of the ankles) to the joint named "head"
// in the rest pose (OFFSETs only), when that pose stands upright (legs and spine in one
// line); else in frame 0's pose; the coordinate axis nearest that direction. Unsure when
// the direction is more than 37 degrees from every axis, or without head and feet (then
// +Y, the common BVH convention).
//
// Thread safety: pure functions on values; safe to call from many threads at once.
// length_units() is constant for the life of the program.
#include <string>
#include <vector>

#include <Eigen/Dense>

#include "emotune/motion/skeleton.h"

namespace emotune::motion {

struct LengthUnit {
  std::string name;       // "m", "dm", "cm", "mm", "in", "asf"
  std::string long_name;  // "centimetres", "ASF units (CMU, 1/0.45 inch)", ...
  double metres = 0.01;   // metres per unit
};
// The candidates, largest first.
const std::vector<LengthUnit>& length_units();
// "m", "dm", "cm", "mm", "in" ("inch", "inches"), "asf" or a positive number of metres per
// unit ("0.0254"); false for anything else.
bool parse_length_unit(const std::string& text, LengthUnit* out);

struct UpAxis {
  int axis = 1;  // 0 = X, 1 = Y, 2 = Z
  int sign = 1;  // +1 or -1
  bool operator==(const UpAxis& o) const { return axis == o.axis && sign == o.sign; }
};
// "x", "y", "z" with an optional sign ("-z", "+y"), either case; false otherwise.
bool parse_up_axis(const std::string& text, UpAxis* out);
std::string up_axis_name(UpAxis up);  // "+Y", "-Z", ...
// The proper rotation (an axis permutation with signs) that turns `up` onto +Y.
Eigen::Matrix3d rotation_to_y_up(UpAxis up);

struct SkeletonUnits {
  LengthUnit unit;
  std::string unit_reason;  // what was measured and what it means in the chosen unit
  bool unit_unsure = false;
  UpAxis up;
  std::string up_reason;
  bool up_unsure = false;
};

// `pose`: one frame's world joint positions (3J values, joint j at 3j .. 3j+2) in the
// file's units and axes. Requires pose.size() == 3 * skeleton.joint_count(). No throw.
SkeletonUnits detect_units(const Skeleton& skeleton, const Eigen::VectorXd& pose);

// Joint positions of the rest pose: OFFSETs only, every rotation zero (J x 3).
Eigen::MatrixX3d rest_pose(const Skeleton& skeleton);

}  // namespace emotune::motion
