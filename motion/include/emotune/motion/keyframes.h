#pragma once
// Keyframe extraction by curve simplification (Lim & Thalmann 2001): start from the first
// and last frames and greedily add the frame with the largest reconstruction error of a
// cubic spline through the current keyframes, until there are q.
//
// Thread safety: pure functions on values; safe to call from many threads at once.
#include <vector>

#include <Eigen/Dense>

#include "emotune/core/errors.h"

namespace emotune::motion {

inline constexpr int kDefaultKeyframes = 13;

// positions: frames x 3J. Returns min(q, frames) increasing frame indices, first and last
// included. The error of a frame is its mean joint distance to the reconstruction.
// Requires q >= 2 and at least 2 frames (throws InvalidArgument).
std::vector<int> select_keyframes(const Eigen::MatrixXd& positions, int q = kDefaultKeyframes);

// The spline through the keyframe rows of `positions`, sampled at every frame.
// requires: at least 2 strictly increasing keyframes (else InvalidArgument, from
// CubicSpline), each a frame of `positions` (not checked).
Eigen::MatrixXd reconstruct_from_keyframes(const Eigen::MatrixXd& positions,
                                           const std::vector<int>& keyframes);

// Mean over frames and joints of the distance between two frames x 3J matrices.
// Throws InvalidArgument unless both have the same, non-empty shape.
double mean_joint_error(const Eigen::MatrixXd& a, const Eigen::MatrixXd& b);
// The same per frame: the mean joint distance of every row (equal shapes assumed, not
// checked).
Eigen::VectorXd frame_joint_errors(const Eigen::MatrixXd& a, const Eigen::MatrixXd& b);

}  // namespace emotune::motion
