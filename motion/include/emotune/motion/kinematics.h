#pragma once
// Forward kinematics (channels -> world positions) and its inverse for export
// (world positions -> channels on a given skeleton).
//
// Convention (the common BVH reading): a joint's local translation is its OFFSET, with
// any position channel replacing that component of the offset (Bandai-Namco files give
// every joint position channels equal to its offset, and the hips' channels are their
// world position); rotation channels are applied in file order, R = R_1 R_2 R_3, and
// world(j) = world(parent) * [R_j | t_j].
//
// Thread safety: pure functions on values; safe to call from many threads at once.
#include <Eigen/Dense>

#include "emotune/core/errors.h"
#include "emotune/motion/skeleton.h"

namespace emotune::motion {

// channels: frames x skeleton.channel_count() (degrees). Returns frames x 3J positions.
Eigen::MatrixXd forward_kinematics(const Skeleton& skeleton, const Eigen::MatrixXd& channels);

// Channel values that reproduce `positions` (frames x 3J) on `skeleton`:
// - each joint's world rotation turns its rest child offsets onto the observed child
//   directions (least squares, Umeyama, for several children; the smallest swing for one
//   child; the parent's rotation for a leaf), children whose observed bone length differs
//   from the offset by more than 5 % (free translations) are left out of that fit;
// - position channels get the observed local translation, so joints with them land
//   exactly; joints without them land at parent + R * offset.
// Rotation channels must name three distinct axes per joint (as all common BVH files do);
// throws InvalidArgument otherwise, or when positions.cols() != 3J. Angles are unwrapped
// to stay continuous.
Eigen::MatrixXd solve_channels(const Skeleton& skeleton, const Eigen::MatrixXd& positions);

// Euler angles (radians) of rotation R for the axis order (a0, a1, a2) with
// R = R_a0(e0) R_a1(e1) R_a2(e2); of the two solutions the one with the smaller largest
// |angle|. Axes must be distinct.
Eigen::Vector3d euler_angles(const Eigen::Matrix3d& R, int a0, int a1, int a2);

}  // namespace emotune::motion
