#pragma once
// Dynamic time warping of two motions (frames x 3J each, same joints), hand-written since
// none of the project's libraries offers it: the classic O(n m) recursion with steps
// (1,0), (0,1), (1,1) and the mean joint distance of two frames as the local cost.
// O(n m) time and memory.
//
// Thread safety: pure functions on values; safe to call from many threads at once.
#include <utility>
#include <vector>

#include <Eigen/Dense>

#include "emotune/core/errors.h"

namespace emotune::motion {

// Mean local cost along the optimal warping path (same units as the positions).
// Throws InvalidArgument for empty inputs, different column counts or a column count
// that is not a multiple of 3.
double dtw_mean_joint_error(const Eigen::MatrixXd& a, const Eigen::MatrixXd& b);

// The optimal warping path itself: (frame of a, frame of b) pairs, both non-decreasing,
// from (0, 0) to (last of a, last of b). Throws as dtw_mean_joint_error.
std::vector<std::pair<int, int>> dtw_path(const Eigen::MatrixXd& a, const Eigen::MatrixXd& b);

}  // namespace emotune::motion
