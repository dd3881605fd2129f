#pragma once
// A motion as the rest of the library sees it: world joint positions per frame on a
// skeleton, plus the frame rate and the length unit. load_motion / save_motion pick the
// format (BVH, PTD, CSV) by file extension.
#include <string>
#include <vector>

#include <Eigen/Dense>

#include "emotune/motion/bvh.h"
#include "emotune/motion/skeleton.h"

namespace emotune::motion {

using Matrix = Eigen::MatrixXd;
using Vector = Eigen::VectorXd;

struct Motion {
  Skeleton skeleton;          // the source skeleton (used to write BVH)
  Matrix positions;           // frames x 3J: joint j of frame f at (f, 3j .. 3j+2)
  double frame_rate = 30.0;   // frames per second
  double metres_per_unit = 0.01;  // length unit of `positions` (0.01: centimetres)

  int frame_count() const { return static_cast<int>(positions.rows()); }
  int joint_count() const { return skeleton.joint_count(); }
  double duration() const;    // seconds from the first to the last frame
  Eigen::Vector3d position(int frame, int joint) const {
    return positions.block<1, 3>(frame, 3 * joint).transpose();
  }
};

// Reads a .bvh (forward kinematics to world positions) or .ptd file. Throws
// MotionFormatError naming the file, the line and the problem. BVH has no unit:
// centimetres are assumed unless the first frame's body is under 5 units tall (metres).
Motion load_motion(const std::string& path);

// A BVH file's motion: forward kinematics, frame rate, and the unit guess above.
Motion motion_from_bvh(const BvhFile& bvh);

// Writes .bvh (rotations solved from the positions on motion.skeleton) or .csv
// (positions), atomically: a temporary file renamed into place. Throws
// std::runtime_error naming the file on failure, or for another extension.
void save_motion(const std::string& path, const Motion& motion);

// Euclidean distance parent -> joint in every frame: frames x J (root column 0).
Matrix bone_lengths(const Motion& motion);

// Speed of every joint between consecutive frames, in units per second:
// (frames - 1) x J. Empty for a single frame.
Matrix joint_speeds(const Motion& motion);

// Bones below the moving root whose length is constant (relative spread below
// `tolerance` of the mean length). False for the moving root and the joints above it
// (a BVH "reference" root that stays at the origin while the hips move) and for free
// translations.
std::vector<bool> rigid_bones(const Motion& motion, double tolerance = 0.01);

// Median length of every bone over the frames (J; root 0).
Vector median_bone_lengths(const Motion& motion);

// The joint that carries the body's global translation: the first joint (parents-first
// order) that moves at all during the motion, or joint 0 for a still motion.
int moving_root(const Motion& motion);

}  // namespace emotune::motion
