#include "emotune/motion/dynamic_time_warping.h"

#include <limits>
#include <stdexcept>

namespace emotune::motion {

namespace {

// The accumulated cost: total(i, j) is the least summed local cost of a path from (0, 0)
// to (i, j), steps(i, j) that path's length.
struct Accumulated {
  Eigen::MatrixXd total;
  Eigen::MatrixXi steps;
};

Accumulated accumulate(const Eigen::MatrixXd& a, const Eigen::MatrixXd& b) {
  if (a.rows() == 0 || b.rows() == 0 || a.cols() != b.cols() || a.cols() % 3 != 0)
    throw InvalidArgument("dynamic time warping: needs two non-empty frames x 3J motions on the same joints");
  const Eigen::Index n = a.rows(), m = b.rows(), J = a.cols() / 3;
  Eigen::MatrixXd cost(n, m);
  for (Eigen::Index i = 0; i < n; ++i) {
    Eigen::VectorXd c = Eigen::VectorXd::Zero(m);
    for (Eigen::Index j = 0; j < J; ++j)
      c += (b.middleCols<3>(3 * j).rowwise() - a.block<1, 3>(i, 3 * j)).rowwise().norm();
    cost.row(i) = c.transpose() / static_cast<double>(J);
  }
  Accumulated acc{Eigen::MatrixXd(n, m), Eigen::MatrixXi(n, m)};
  for (Eigen::Index i = 0; i < n; ++i) {
    for (Eigen::Index j = 0; j < m; ++j) {
      double best = 0.0;
      int length = 0;
      if (i > 0 || j > 0) {
        best = std::numeric_limits<double>::infinity();
        auto consider = [&](Eigen::Index pi, Eigen::Index pj) {
          if (pi >= 0 && pj >= 0 && acc.total(pi, pj) < best) best = acc.total(pi, pj), length = acc.steps(pi, pj);
        };
        consider(i - 1, j - 1);
        consider(i - 1, j);
        consider(i, j - 1);
      }
      acc.total(i, j) = best + cost(i, j);
      acc.steps(i, j) = length + 1;
    }
  }
  return acc;
}

}  // namespace

double dtw_mean_joint_error(const Eigen::MatrixXd& a, const Eigen::MatrixXd& b) {
  const Accumulated acc = accumulate(a, b);
  return acc.total(a.rows() - 1, b.rows() - 1) / acc.steps(a.rows() - 1, b.rows() - 1);
}

std::vector<std::pair<int, int>> dtw_path(const Eigen::MatrixXd& a, const Eigen::MatrixXd& b) {
  const Accumulated acc = accumulate(a, b);
  // Back from the end along the predecessor the forward pass chose (same order of ties).
  std::vector<std::pair<int, int>> path;
  int i = static_cast<int>(a.rows()) - 1, j = static_cast<int>(b.rows()) - 1;
  path.emplace_back(i, j);
  while (i > 0 || j > 0) {
    int bi = -1, bj = -1;
    double best = std::numeric_limits<double>::infinity();
    for (auto [pi, pj] : {std::pair{i - 1, j - 1}, std::pair{i - 1, j}, std::pair{i, j - 1}})
      if (pi >= 0 && pj >= 0 && acc.total(pi, pj) < best) best = acc.total(pi, pj), bi = pi, bj = pj;
    i = bi, j = bj;
    path.emplace_back(i, j);
  }
  return {path.rbegin(), path.rend()};
}

}  // namespace emotune::motion
