#pragma once
// Natural cubic spline through (t_i, y_i) with many value columns at once; hand-written
// because Eigen's (unsupported) Spline module fits B-splines on [0, 1] with a fixed
// dimension, while keyframe reconstruction needs arbitrary knot times and 3J columns.
//
// Thread safety: a value; evaluate() is const and safe from many threads at once.
#include <Eigen/Dense>

#include "emotune/core/errors.h"

namespace emotune::motion {

class CubicSpline {
 public:
  // times: n strictly increasing knots (n >= 2; two knots give a straight line);
  // values: n x D. Throws InvalidArgument otherwise.
  CubicSpline(const Eigen::VectorXd& times, const Eigen::MatrixXd& values);
  // One row per query time; times outside the knots continue the end segments.
  Eigen::MatrixXd evaluate(const Eigen::VectorXd& query_times) const;

 private:
  Eigen::VectorXd t_;
  Eigen::MatrixXd y_, m_;  // values and second derivatives at the knots
};

}  // namespace emotune::motion
