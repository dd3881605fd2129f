#pragma once
// Per-keyframe features (paper Eq. 1): the pose (3J positions) and the velocity from the
// previous keyframe, (p_k - p_{k-1}) / (t_k - t_{k-1}) (zero for the first keyframe):
// a q x 6J matrix for a normalized motion. The pose is taken relative to the moving
// root's horizontal (x, z) position, so where a walk has got to does not drown how it
// walks; the velocities stay world velocities and carry the travel. A motion vector is
// the concatenation over keyframes of each keyframe's feature projected by a PCA fitted
// on keyframe features. The inverse, decode_keyframes, recovers keyframe times with
// Eq. 2 (least squares over joints) and the root's path by integrating its velocity.
//
// Thread safety: pure functions on values; safe to call from many threads at once.
#include <limits>
#include <vector>

#include "emotune/core/errors.h"
#include "emotune/core/pca.h"
#include "emotune/motion/motion.h"

namespace emotune::motion {

// positions: frames x 3J; keyframes: increasing frame indices; frame_rate in Hz;
// root: the joint whose horizontal position the poses are relative to.
Matrix keyframe_features(const Matrix& positions, const std::vector<int>& keyframes,
                         double frame_rate, int root);

// Phase-free summary of a normalized motion for the ranker (7J values): every joint's
// mean speed, and the mean and standard deviation of its root-relative position (x, z
// relative to the root's horizontal position, y as is). Keyframe k of one take and of
// another need not be the same phase of the action; these statistics do not depend on it.
Vector motion_statistics(const Matrix& positions, double frame_rate, int root);

// q x 6J features -> 1 x (q k) vector of PCA projections. pca == nullptr: no PCA, the
// features themselves, row after row.
Vector motion_vector(const Matrix& features, const emotune::Pca* pca);
// The inverse of motion_vector for q keyframes. Throws InvalidArgument when q <= 0 or the
// vector's length is not a multiple of q, and as Pca::reconstruct for a wrong size.
Matrix keyframe_features_from_vector(const Vector& motion_vector, int q, const emotune::Pca* pca);

struct DecodedKeyframes {
  Matrix poses;   // q x 3J, world positions (the root's path integrated)
  Vector times;   // q seconds, times(0) = 0, strictly increasing
};

// Eq. 2 on root-relative poses: with u_kj = v_kj - (horizontal root velocity v_k,root),
// duration of segment k = argmin_d sum_j |u_kj d - (r_kj - r_(k-1)j)|^2
// = sum_j u.dr / sum_j u.u, clamped to at least `min_duration` seconds and to at least
// max_j |dr_j| / max_speed (no joint moves faster relative to the root than `max_speed`
// on average over a segment). Returns q durations, the first 0.
Vector keyframe_durations(const Matrix& features, double min_duration, int root,
                          double max_speed = std::numeric_limits<double>::infinity());
// Keyframes at the given segment durations (q values, the first ignored, the others
// positive): the root moves by its horizontal velocity times each duration.
DecodedKeyframes place_keyframes(const Matrix& features, const Vector& durations, int root);
// place_keyframes at keyframe_durations.
DecodedKeyframes decode_keyframes(const Matrix& features, double min_duration, int root,
                                  double max_speed = std::numeric_limits<double>::infinity());

// Frames at `frame_rate` from 0 to the last keyframe time along the monotone cubic
// (MonotoneSpline: no overshoot between keyframes, so synthesized limbs do not whip).
// Throws InvalidArgument unless the last time is >= 0, the frame rate > 0 and the frames
// at most 2^22 (a damaged model's may be anything).
Matrix frames_from_keyframes(const DecodedKeyframes& keys, double frame_rate);

}  // namespace emotune::motion
