#pragma once
// MotionExemplars: real takes as the synthesis, one per class of the training takes. A
// spline through 13 keyframes of a blended motion vector averages a wave's cycles, a walk's
// arm swing and an in-place action's sway away (docs/design/expressive-synthesis.md); a
// take keeps them. Each class keeps one training take whose expressiveness metrics
// (joint-group speeds, duration, hand cycles; motion_metrics.h) are near the class's means
// as it plays (its drift replaced and its bones restored can move a standing foot a fifth
// faster) and, of those within 10 % of them, the one nearest the class's takes in
// time-warped poses. Neighbouring classes' takes are registered in time by dynamic time
// warping of their root-relative poses, and a blend between two class strengths moves
// both the pose of each registered pair of frames and its time linearly with the strength:
// at a class's strength the motion is its take, between two its speeds, duration and
// cycles go from one take's to the other's, and no joint moves faster than in either take.
//
// Thread safety: MotionExemplars is a value; the free functions read their arguments only
// and may run on many threads at once.
#include <cstddef>
#include <functional>
#include <utility>
#include <vector>

#include "emotune/core/errors.h"
#include "emotune/motion/motion.h"
#include "emotune/motion/motion_dataset.h"
#include "emotune/motion/motion_metrics.h"

namespace emotune::motion {

struct Exemplar {
  double strength = 0.0;  // the mean strength of its class's training takes
  Matrix positions;       // frames x 3J, metres, normalized, in whole micrometres (what a file keeps)
};

struct MotionExemplars {
  std::vector<Exemplar> takes;  // increasing strength
  // registration[k]: the DTW path of takes[k] and takes[k + 1], frame pairs, both
  // non-decreasing, from (0, 0) to (last of takes[k], last of takes[k + 1]).
  std::vector<std::vector<std::pair<int, int>>> registration;
  bool empty() const { return takes.empty(); }
};

// The index of the motion nearest the mean of `metrics`: the least sum over the
// expressiveness quantities of the squared log ratio to their mean (a quantity NaN or not
// positive in any motion is left out); ties go to the lower index. Throws InvalidArgument
// when empty.
std::size_t metric_medoid(const std::vector<MotionMetrics>& metrics);

// A class's exemplar is one of its kExemplarCandidates takes nearest its metric means,
// each judged as it will play (its drift replaced, then `finish`ed): of those within
// kExemplarTolerance of every mean, the one nearest the class's takes (least mean joint
// error after DTW, summed over them); when none is, the one whose worst quantity is off
// the least.
inline constexpr std::size_t kExemplarCandidates = 3;
inline constexpr double kExemplarTolerance = 0.10;

// The exemplars of `selected` takes (normalized, metres) with their strengths and class
// levels (both per selected take): per level the take chosen as above, at the level's mean
// strength, its drift (the average over a second about each frame) replaced by that of
// the class's takes registered to it (not finished: `finish` is what synthesis does to the
// frames, e.g. bones restored and feet above the floor; none when empty); ordered by
// strength, neighbours registered (DTW of root_relative_poses about `root`). Throws
// InvalidArgument when the sizes differ or nothing is selected.
MotionExemplars motion_exemplars(const std::vector<Take>& takes, const std::vector<int>& selected,
                                 const Vector& strengths, const std::vector<int>& levels, int root,
                                 const std::function<void(Matrix&)>& finish = {});

// The frames (metres) at `strength`: between two exemplars' strengths their blend along
// the registration (duration and poses interpolated, the takes' frame-to-frame jitter
// kept), at or beyond the outermost one that take. Throws InvalidArgument when empty or
// a registration is missing.
Matrix blend_exemplars(const MotionExemplars& exemplars, double strength);

// `positions` (frames x 3J) played `rate` times as fast (> 1 faster), linearly resampled:
// the same path, every speed times `rate`, the first and last frames kept.
Matrix played_faster(const Matrix& positions, double rate);

}  // namespace emotune::motion
