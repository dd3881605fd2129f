#pragma once
// Shared numeric types of emotune_core. Samples are rows: a data set of n samples
// with d features is an n x d Matrix.
//
// Thread safety: plain Eigen values; const use from many threads at once is safe,
// a copy costs its size.
#include <Eigen/Dense>
#include <cstdint>
#include <string>

#include "emotune/core/errors.h"

namespace emotune {

using Matrix = Eigen::MatrixXd;
using Vector = Eigen::VectorXd;

}  // namespace emotune
