#pragma once
// Per-keyframe features (paper Eq. 1): the pose (3J positions) and the velocity from the
// previous keyframe, (p_k - p_{k-1}) / (t_k - t_{k-1}) (zero for the first keyframe):
// a q x 6J matrix for a normalized motion. A motion vector is the concatenation over
// keyframes of each keyframe's feature projected by a PCA fitted on keyframe features.
// The inverse, decode_keyframes, recovers keyframe times from poses and velocities with
// Eq. 2 (least squares over joints).
#include <vector>

#include "emotune/core/pca.h"
#include "emotune/motion/motion.h"

namespace emotune::motion {

// positions: frames x 3J; keyframes: increasing frame indices; frame_rate in Hz.
Matrix keyframe_features(const Matrix& positions, const std::vector<int>& keyframes,
                         double frame_rate);

// q x 6J features -> 1 x (q k) vector of PCA projections. pca == nullptr: no PCA, the
// features themselves, row after row.
Vector motion_vector(const Matrix& features, const emotune::Pca* pca);
// The inverse of motion_vector for q keyframes.
Matrix keyframe_features_from_vector(const Vector& motion_vector, int q, const emotune::Pca* pca);

struct DecodedKeyframes {
  Matrix poses;   // q x 3J
  Vector times;   // q seconds, times(0) = 0, strictly increasing
};

// Eq. 2: duration of segment k = argmin_d sum_j |v_kj d - (p_kj - p_(k-1)j)|^2
// = sum_j v.dp / sum_j v.v, clamped to at least `min_duration` seconds.
DecodedKeyframes decode_keyframes(const Matrix& features, double min_duration);

// Frames at `frame_rate` from 0 to the last keyframe time along the cubic spline.
Matrix frames_from_keyframes(const DecodedKeyframes& keys, double frame_rate);

}  // namespace emotune::motion
