#pragma once
// Shared numeric types of emotune_core. Samples are rows: a data set of n samples
// with d features is an n x d Matrix.
#include <Eigen/Dense>
#include <cstdint>
#include <stdexcept>
#include <string>

namespace emotune {

using Matrix = Eigen::MatrixXd;
using Vector = Eigen::VectorXd;

// Thrown for invalid arguments to a trainer or model (wrong shapes, empty data, ...).
class InvalidArgument : public std::invalid_argument {
 public:
  using std::invalid_argument::invalid_argument;
};

}  // namespace emotune
