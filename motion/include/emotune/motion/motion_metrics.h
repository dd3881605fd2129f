#pragma once
// Motion metrics shared by the model's training and the evaluation: how fast each joint
// group moves (from the world joint positions, i.e. forward kinematics of the file), how
// long the motion lasts and how many hand cycles it holds. They say whether a synthesized
// motion is as expressive as the takes of the class it should reproduce; they depend on
// no model, so the model and the evaluation both build on them.
// Thread safety: pure functions of their arguments; safe from many threads at once.
#include <string>
#include <vector>

#include "emotune/motion/motion.h"

namespace emotune::motion {

// The joints of each group, by name (case-insensitive). Hands: joints named like a hand or
// wrist, not those below one (fingers). Feet: the first joint of a chain named like a foot
// or ankle (else a toe). Head: the first joint named like a head. Root: body_root. The
// groups depend on the skeleton alone, not on which joints a motion happens to move (a
// synthesized reference root may drift with the body). A group may be empty.
struct JointGroups {
  std::vector<int> hands, feet, head, root;
};
enum class JointGroup { Hands, Feet, Head, Root };
inline constexpr JointGroup kJointGroups[] = {JointGroup::Hands, JointGroup::Feet, JointGroup::Head, JointGroup::Root};
const char* joint_group_name(JointGroup group);  // "hands", "feet", "head", "root"

// Joints named like a wrist or hand ("Hand", "Wrist", case-insensitive), not those below
// one (finger joints such as LeftHandIndex1 under LeftHand).
std::vector<int> wrist_joints(const Skeleton& skeleton);
// The joint that carries the body: the deepest common ancestor of the hands and feet
// (Bandai-Namco's and CMU's Hips); `fallback` (a joint index) without two such limbs.
int body_root(const Skeleton& skeleton, int fallback);
JointGroups joint_groups(const Skeleton& skeleton, int fallback_root);
const std::vector<int>& members(const JointGroups& groups, JointGroup group);

// Mean over frames and wrist_joints of their speed (m/s) in a motion in metres; 0 when it
// has no wrist or a single frame.
double mean_wrist_speed(const Motion& metres);

// What one motion shows. Speeds in m/s (the positions scaled by metres_per_unit), the mean
// over the frames and the group's joints; NaN for an empty group or a single frame.
// hand_cycles: the mean over the hands of half the number of zero crossings of the hand's
// velocity about the moving root along its main axis (the velocity's first principal
// direction), a crossing counted when the velocity goes from above +h to below -h or back,
// h = kCycleHysteresis x its RMS (so jitter about zero is not a cycle); NaN without hands.
struct MotionMetrics {
  double speed[4] = {NAN, NAN, NAN, NAN};  // indexed by JointGroup
  double duration = 0.0;                   // s
  double hand_cycles = NAN;
  double group_speed(JointGroup g) const { return speed[static_cast<int>(g)]; }
};
inline constexpr double kCycleHysteresis = 0.25;
MotionMetrics motion_metrics(const Motion& motion);

// Zero crossings (with the hysteresis above) of a 1-D signal, relative to its RMS.
int hysteresis_zero_crossings(const Vector& signal, double hysteresis = kCycleHysteresis);

// The quantities the expressiveness goal compares, in a fixed order: the four group speeds,
// the duration and the hand cycles.
inline constexpr int kExpressivenessQuantities = 6;
const char* expressiveness_quantity_name(int quantity);  // "hands", ..., "duration", "hand cycles"
double expressiveness_quantity(const MotionMetrics& metrics, int quantity);

// The mean of each quantity over motions (NaN entries left out of their mean).
MotionMetrics mean_metrics(const std::vector<MotionMetrics>& metrics);

}  // namespace emotune::motion
