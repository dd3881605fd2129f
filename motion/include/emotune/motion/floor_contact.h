#pragma once
// Feet kept on or above the floor the takes stand on. A blend of takes whose steps are
// out of phase averages each leg's swing towards a straight leg, which reaches lower
// than any bent one: the synthesized walks' toes went through the takes' floor before this
// pass (docs/design/planted-feet.md).
//
// Thread safety: free functions that touch only their arguments (those taking `positions`
// by reference change it in place); safe to call from many threads at once.
#include <vector>

#include "emotune/motion/motion.h"

namespace emotune::motion {

// A leg: four joints, each the parent of the next, ending in a joint named like a toe.
struct Leg {
  int hip = -1, knee = -1, ankle = -1, toe = -1;
};

// Every chain hip -> knee -> ankle -> toe whose last joint's name contains "toe"
// (case-insensitive), whose parent's does not (a toe's end joint below it is not another
// leg), and which has three ancestors. Empty when there is none.
std::vector<Leg> find_legs(const Skeleton& skeleton);

// The lowest height (y) of any leg's ankle or toe over all frames of `positions`
// (frames x 3J, Y up); +infinity without legs or frames.
double lowest_foot_height(const Matrix& positions, const std::vector<Leg>& legs);

// Moves frame f's ankle of `leg` to `ankle_target`, or along the way there as far as the
// leg reaches, and its toe to the moved ankle + `foot`; the knee re-solved by two-bone
// inverse kinematics: the hip stays, thigh and shin keep their lengths in that frame, the
// knee bends in the plane it bent in, or towards the toe when the leg was straight.
// Returns where the ankle went. `foot` should keep the ankle-toe bone's length.
Eigen::Vector3d reach_ankle(Matrix& positions, Eigen::Index f, const Leg& leg, const Eigen::Vector3d& ankle_target,
                            const Eigen::Vector3d& foot);

// In every frame where a leg's ankle or toe is below `floor`, the foot (ankle and toe)
// is raised by that depth (reach_ankle: the knee re-solved, an ankle the raised leg
// cannot reach raised only as far as it reaches). Nothing changes for a floor of
// -infinity or frames already above it.
void keep_feet_above_floor(Matrix& positions, const std::vector<Leg>& legs, double floor);

}  // namespace emotune::motion
