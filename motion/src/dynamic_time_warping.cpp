#include "emotune/motion/dynamic_time_warping.h"

#include <limits>
#include <stdexcept>
#include <vector>

namespace emotune::motion {

double dtw_mean_joint_error(const Eigen::MatrixXd& a, const Eigen::MatrixXd& b) {
  if (a.rows() == 0 || b.rows() == 0 || a.cols() != b.cols() || a.cols() % 3 != 0)
    throw std::invalid_argument("dtw_mean_joint_error: needs two non-empty frames x 3J motions on the same joints");
  const Eigen::Index n = a.rows(), m = b.rows(), J = a.cols() / 3;
  Eigen::MatrixXd cost(n, m);
  for (Eigen::Index i = 0; i < n; ++i) {
    Eigen::VectorXd c = Eigen::VectorXd::Zero(m);
    for (Eigen::Index j = 0; j < J; ++j)
      c += (b.middleCols<3>(3 * j).rowwise() - a.block<1, 3>(i, 3 * j)).rowwise().norm();
    cost.row(i) = c.transpose() / static_cast<double>(J);
  }
  // total(i, j): least accumulated cost of a path to (i, j); steps(i, j): its length.
  Eigen::MatrixXd total(n, m);
  Eigen::MatrixXi steps(n, m);
  for (Eigen::Index i = 0; i < n; ++i) {
    for (Eigen::Index j = 0; j < m; ++j) {
      double best = 0.0;
      int length = 0;
      if (i > 0 || j > 0) {
        best = std::numeric_limits<double>::infinity();
        auto consider = [&](Eigen::Index pi, Eigen::Index pj) {
          if (pi >= 0 && pj >= 0 && total(pi, pj) < best) best = total(pi, pj), length = steps(pi, pj);
        };
        consider(i - 1, j - 1);
        consider(i - 1, j);
        consider(i, j - 1);
      }
      total(i, j) = best + cost(i, j);
      steps(i, j) = length + 1;
    }
  }
  return total(n - 1, m - 1) / steps(n - 1, m - 1);
}

}  // namespace emotune::motion
