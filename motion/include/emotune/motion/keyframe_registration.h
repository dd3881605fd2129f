#pragma once
// Keyframes registered in phase across the takes of one action (after Kovar & Gleicher
// 2003, "Flexible automatic motion blending with registration curves"): every take is
// aligned to a reference take by dynamic time warping of root-relative poses, and its
// keyframes are the frames matched to common keyframes in the reference's time, so
// keyframe k is the same phase of the action in every take. Keyframes chosen per take
// (select_keyframes) fall at unrelated phases, and a blend of two takes' keyframes then
// averages their swings away.
//
// Thread safety: pure functions on values; safe to call from many threads at once
// (medoid_by_dtw starts `jobs` threads of its own).
#include <vector>

#include "emotune/core/errors.h"
#include "emotune/motion/motion.h"

namespace emotune::motion {

// positions (frames x 3J) with the root's horizontal (x, z) position taken off every
// joint: where a take has travelled to plays no part in its alignment.
Matrix root_relative_poses(const Matrix& positions, int root);

// Index of the medoid of `poses` (each frames x 3J, same joints): the one with the least
// summed DTW mean joint error to the others, every pair on `jobs` threads (0 = all
// cores). Ties go to the lower index. Throws InvalidArgument when empty.
int medoid_by_dtw(const std::vector<Matrix>& poses, int jobs = 0);

// For every frame of the reference, the middle of the take's frames that the DTW path of
// (reference_poses, poses) matches to it: non-decreasing, from 0 to the take's last frame.
// Throws as dtw_path.
std::vector<int> matched_frames(const Matrix& reference_poses, const Matrix& poses);

// A take's keyframes at the reference keyframes `reference_keys` (increasing reference
// frames, the first 0 and the last the reference's last) through its `matched` frames:
// the first 0, the last frames - 1, nudged apart where several keyframes match one frame.
// Throws InvalidArgument when there are fewer than 2 keyframes or the take has fewer
// frames than keyframes.
std::vector<int> registered_keyframes(const std::vector<int>& matched, const std::vector<int>& reference_keys,
                                      int frames);

// Curve simplification (select_keyframes) over all takes at once in the reference's time:
// starting from the reference's first and last frames, greedily add the reference frame
// whose registered frames the takes' splines reconstruct worst on average, until there
// are q (fewer when the reference or a take is shorter). positions[t]: take t (frames x
// 3J), matched[t]: its matched_frames against the reference. Throws InvalidArgument
// without takes, when positions and matched differ in size, or for q < 2.
std::vector<int> select_common_keyframes(const std::vector<const Matrix*>& positions,
                                         const std::vector<std::vector<int>>& matched, int q);

}  // namespace emotune::motion
