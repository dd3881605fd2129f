#include "emotune/motion/cubic_spline.h"

#include <stdexcept>

namespace emotune::motion {

CubicSpline::CubicSpline(const Eigen::VectorXd& times, const Eigen::MatrixXd& values) : t_(times), y_(values) {
  const Eigen::Index n = times.size();
  if (n < 2 || values.rows() != n) throw InvalidArgument("CubicSpline: needs >= 2 knots, one value row each");
  for (Eigen::Index i = 1; i < n; ++i)
    if (!(times[i] > times[i - 1])) throw InvalidArgument("CubicSpline: knot times must increase strictly");
  // Natural spline: second derivatives m with m_0 = m_{n-1} = 0, tridiagonal system
  // solved by the Thomas algorithm for all columns at once.
  m_ = Eigen::MatrixXd::Zero(n, values.cols());
  if (n == 2) return;
  const Eigen::Index inner = n - 2;
  Eigen::VectorXd diag(inner), upper(inner);
  Eigen::MatrixXd rhs(inner, values.cols());
  for (Eigen::Index i = 1; i <= inner; ++i) {
    const double h0 = t_[i] - t_[i - 1], h1 = t_[i + 1] - t_[i];
    diag[i - 1] = 2.0 * (h0 + h1);
    upper[i - 1] = h1;
    rhs.row(i - 1) = 6.0 * ((y_.row(i + 1) - y_.row(i)) / h1 - (y_.row(i) - y_.row(i - 1)) / h0);
  }
  for (Eigen::Index i = 1; i < inner; ++i) {  // forward sweep; sub-diagonal = h of row i
    const double lower = t_[i + 1] - t_[i];
    const double w = lower / diag[i - 1];
    diag[i] -= w * upper[i - 1];
    rhs.row(i) -= w * rhs.row(i - 1);
  }
  m_.row(inner) = rhs.row(inner - 1) / diag[inner - 1];
  for (Eigen::Index i = inner - 2; i >= 0; --i) m_.row(i + 1) = (rhs.row(i) - upper[i] * m_.row(i + 2)) / diag[i];
}

Eigen::MatrixXd CubicSpline::evaluate(const Eigen::VectorXd& query) const {
  const Eigen::Index n = t_.size();
  Eigen::MatrixXd out(query.size(), y_.cols());
  Eigen::Index k = 0;
  for (Eigen::Index q = 0; q < query.size(); ++q) {
    const double t = query[q];
    if (k > 0 && t < t_[k]) k = 0;
    while (k < n - 2 && t > t_[k + 1]) ++k;
    const double h = t_[k + 1] - t_[k];
    const double a = (t_[k + 1] - t) / h, b = (t - t_[k]) / h;
    out.row(q) = a * y_.row(k) + b * y_.row(k + 1) +
                 ((a * a * a - a) * m_.row(k) + (b * b * b - b) * m_.row(k + 1)) * (h * h / 6.0);
  }
  return out;
}

}  // namespace emotune::motion
