#pragma once
// Planted feet in synthesized walks: a footskate cleanup after Kovar, Schreiner & Gleicher
// (2002). Thirteen keyframes hold no 14 steps per foot, and a blend of out-of-phase steps
// averages the legs' swing away, so the synthesized feet glide with the hips (how often
// they are planted, with and without this pass: docs/design/planted-feet.md and
// docs/EVALUATION.md "Motion"). The stance phases come from the motion itself, so every
// walking model gets them.
//
// Thread safety: free functions that touch only their arguments (a motion or positions
// taken by reference are changed in place); safe to call from many threads at once.
#include <vector>

#include "emotune/motion/floor_contact.h"
#include "emotune/motion/motion.h"

namespace emotune::motion {

// Frames [first, last] in which one leg's foot bears the weight.
struct Stance {
  Eigen::Index first = 0, last = 0;
};

// The root's straight-line travel (m/s) of a walk, whose feet are planted: below it the
// motion does not travel; above it is a run (people change from a walk to a run near
// 2 m/s; the shipped walks stay below, their runs and dashes above), which stands for less
// of its stride than a walk and has flight: planting its feet as a walk's made the energy
// run's held-out synthesis worse (docs/design/planted-feet.md).
inline constexpr double kMinPlantingTravelSpeed = 0.3;
inline constexpr double kMaxPlantingTravelSpeed = 2.2;

// Stance phases of two legs (positions: frames x 3J in metres, Y up), one list per leg in
// time order, from the gait phase: d = the first toe's distance ahead of the second along
// the root's heading (its travel over a second). Between an extremum of d where a leg is
// in front and the next one where it is behind, that leg pushes the body forward: its
// stance, widened on both sides so that it covers `stance_share` of the stride (the
// double support). Extrema count when d turns back by a fifth of its range; two closer
// than a third of the median gap between extrema are a wobble and dropped. Empty lists
// unless there are exactly two legs and the root's straight-line travel is a walk's
// (kMinPlantingTravelSpeed .. kMaxPlantingTravelSpeed).
std::vector<std::vector<Stance>> find_stances(const Matrix& positions, const std::vector<Leg>& legs, int root_joint,
                                              double frame_rate, double stance_share = 0.6);

// Each stance's foot (ankle and toe) held where it was at the stance's middle frame,
// lowered to within `clearance` of `floor` (never below it); between two stances of a leg
// the correction moves by a smoothstep from the first's to the second's, from and back to
// none before the first and after the last stance; a swing whose toe stays lower than
// `swing_height` above the floor is lifted by a sin^2 bump to reach it at mid-swing (the
// walk takes' toes rise well above it, the blends' hardly: they glide low); the foot's direction turns to the
// stance's over `blend_frames` around it. Knees by reach_ankle (hips kept, bone lengths
// kept); a stance is cut to the frames around its middle in which the leg reaches its
// pin. Then the feet are kept above the floor. positions in metres.
void plant_feet(Matrix& positions, const std::vector<Leg>& legs, const std::vector<std::vector<Stance>>& stances,
                double floor, double clearance = 0.005, double swing_height = 0.08, int blend_frames = 4);

// find_stances and plant_feet on a motion in its own units (`floor` in metres, as the
// model stores it); nothing for a motion that does not walk. Where a planted leg's knee,
// ankle or toe then moves faster than `max_joint_speed` m/s (or than that leg did before,
// when it was faster), the stances next to it are shortened, up to 8 times; a motion
// still too fast after that is left as it was. max_joint_speed 0: no limit.
void plant_walking_feet(Motion& motion, int root_joint, double floor, double max_joint_speed);

}  // namespace emotune::motion
