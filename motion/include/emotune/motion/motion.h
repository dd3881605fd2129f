#pragma once
// A motion as the rest of the library sees it: world joint positions per frame on a
// skeleton, plus the frame rate and the length unit. load_motion / save_motion pick the
// format (BVH, PTD, CSV) by file extension.
//
// Thread safety: Motion is a value (copying one copies its frames); the free functions
// read their arguments only and may run on many threads at once.
#include <optional>
#include <string>
#include <vector>

#include <Eigen/Dense>

#include "emotune/motion/bvh.h"
#include "emotune/motion/skeleton.h"
#include "emotune/motion/skeleton_units.h"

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

// How a file is read: the unit and the up axis are detected from the skeleton
// (skeleton_units.h) unless given; a leading reference pose (reference_pose.h) is left
// out unless keep_first_frame.
struct MotionReadOptions {
  std::optional<LengthUnit> unit;  // --units
  std::optional<UpAxis> up;        // --up
  bool keep_first_frame = false;
};

// What reading decided, for the user: the unit and up axis (given or detected, with the
// reasons), whether frame 1 was left out, and the reader's warnings (accepted format
// variations, an unsure unit or axis).
struct MotionReadReport {
  SkeletonUnits units;
  bool unit_given = false, up_given = false;
  bool reference_pose_left_out = false;
  std::vector<std::string> warnings;
};

// Reads a .bvh (forward kinematics to world positions, turned to Y up) or .ptd file.
// Throws MotionFormatError naming the file, the line and the problem, and
// std::runtime_error naming the file for any other extension.
Motion load_motion(const std::string& path, const MotionReadOptions& options = {},
                   MotionReadReport* report = nullptr);

// A BVH file's motion: forward kinematics, frame rate, the unit and up axis as above; the
// positions, offsets and end sites are turned to Y up (the BVH written from the motion is
// then Y up). `*first_frame` (when given) is set to the index of the file's frame that
// became frame 0 (1 when a reference pose was left out).
Motion motion_from_bvh(const BvhFile& bvh, const MotionReadOptions& options = {},
                       MotionReadReport* report = nullptr, int* first_frame = nullptr);

// Writes .bvh (rotations solved from the positions on motion.skeleton) or .csv
// (positions), atomically: a temporary file renamed into place (an existing file is
// replaced: whether it may be is the caller's check). Throws FileError naming the file
// on failure, std::runtime_error naming it for another extension, InvalidArgument as
// solve_channels for a .bvh.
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
