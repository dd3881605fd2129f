#pragma once
// A leading reference pose: many BVH conversions (CMU's among them) put the skeleton's
// rest pose (a T-pose) in frame 1 before the take itself, so the jump into the motion
// would count as its fastest movement. Frame 1 is such a pose when
// - every rotation channel of the joints below the ROOT is zero there (within 0.01
//   degrees: it is the rest pose) and not in frame 2, and
// - the pose (joint positions relative to the ROOT) jumps from frame 1 to frame 2 by
//   more than 3 times the 95th percentile of the later frame-to-frame changes and by
//   more than 5 cm.
//
// Thread safety: pure functions on values; safe to call from many threads at once.
#include <Eigen/Dense>

#include "emotune/motion/bvh.h"

namespace emotune::motion {

// positions: forward_kinematics(bvh.skeleton, bvh.channels); metres_per_unit: the
// file's unit. False for fewer than 3 frames. No throw.
bool starts_with_reference_pose(const BvhFile& bvh, const Eigen::MatrixXd& positions, double metres_per_unit);

}  // namespace emotune::motion
