#pragma once
// Shape-preserving (monotone) piecewise cubic Hermite interpolation, Fritsch & Carlson
// 1980 (PCHIP), many value columns at once. Used for synthesis: unlike the natural
// spline, a segment never overshoots its two keyframes, and each tangent depends only on
// the two neighbouring segments, so a short segment next to a long one cannot whip.
// Hand-written: neither Eigen nor OpenCV has one, and Boost's is per scalar column.
//
// Thread safety: a value; evaluate() is const and safe from many threads at once.
#include <Eigen/Dense>

#include "emotune/core/errors.h"

namespace emotune::motion {

class MonotoneSpline {
 public:
  // times: n strictly increasing knots (n >= 2); values: n x D. Throws
  // InvalidArgument otherwise. Each column is monotone between knots where its
  // values are, and extremes stay at the knots.
  MonotoneSpline(const Eigen::VectorXd& times, const Eigen::MatrixXd& values);
  // One row per query time; times outside the knots are clamped to the end knots.
  Eigen::MatrixXd evaluate(const Eigen::VectorXd& query_times) const;

 private:
  Eigen::VectorXd t_;
  Eigen::MatrixXd y_, slope_;  // values and first derivatives at the knots
};

}  // namespace emotune::motion
