#include "emotune/motion/monotone_spline.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace emotune::motion {

namespace {
// End tangent: the three-point estimate, kept the sign of the end secant and at most
// 3 x it (Fritsch & Carlson's condition for monotonicity).
double end_slope(double h0, double h1, double d0, double d1) {
  const double m = ((2 * h0 + h1) * d0 - h0 * d1) / (h0 + h1);
  if (m * d0 <= 0) return 0.0;
  if (d0 * d1 < 0 && std::abs(m) > 3 * std::abs(d0)) return 3 * d0;
  return m;
}
}  // namespace

MonotoneSpline::MonotoneSpline(const Eigen::VectorXd& times, const Eigen::MatrixXd& values) : t_(times), y_(values) {
  const Eigen::Index n = times.size(), D = values.cols();
  if (n < 2 || values.rows() != n) throw InvalidArgument("MonotoneSpline: needs >= 2 knots, one value row each");
  for (Eigen::Index i = 1; i < n; ++i)
    if (!(times[i] > times[i - 1])) throw InvalidArgument("MonotoneSpline: knot times must increase strictly");
  Eigen::VectorXd h(n - 1);
  Eigen::MatrixXd secant(n - 1, D);
  for (Eigen::Index i = 0; i + 1 < n; ++i) {
    h[i] = t_[i + 1] - t_[i];
    secant.row(i) = (y_.row(i + 1) - y_.row(i)) / h[i];
  }
  slope_ = Eigen::MatrixXd::Zero(n, D);
  if (n == 2) {
    slope_.row(0) = slope_.row(1) = secant.row(0);
    return;
  }
  for (Eigen::Index c = 0; c < D; ++c) {
    for (Eigen::Index i = 1; i + 1 < n; ++i) {
      const double d0 = secant(i - 1, c), d1 = secant(i, c);
      if (d0 * d1 <= 0) continue;  // a local extreme: flat there
      const double w0 = 2 * h[i] + h[i - 1], w1 = h[i] + 2 * h[i - 1];
      slope_(i, c) = (w0 + w1) / (w0 / d0 + w1 / d1);
    }
    slope_(0, c) = end_slope(h[0], h[1], secant(0, c), secant(1, c));
    slope_(n - 1, c) = end_slope(h[n - 2], h[n - 3], secant(n - 2, c), secant(n - 3, c));
  }
}

Eigen::MatrixXd MonotoneSpline::evaluate(const Eigen::VectorXd& query) const {
  const Eigen::Index n = t_.size();
  Eigen::MatrixXd out(query.size(), y_.cols());
  Eigen::Index k = 0;
  for (Eigen::Index q = 0; q < query.size(); ++q) {
    const double t = std::clamp(query[q], t_[0], t_[n - 1]);
    if (k > 0 && t < t_[k]) k = 0;
    while (k < n - 2 && t > t_[k + 1]) ++k;
    const double h = t_[k + 1] - t_[k], s = (t - t_[k]) / h;
    const double h00 = (1 + 2 * s) * (1 - s) * (1 - s), h10 = s * (1 - s) * (1 - s);
    const double h01 = s * s * (3 - 2 * s), h11 = s * s * (s - 1);
    out.row(q) = h00 * y_.row(k) + h10 * h * slope_.row(k) + h01 * y_.row(k + 1) + h11 * h * slope_.row(k + 1);
  }
  return out;
}

}  // namespace emotune::motion
