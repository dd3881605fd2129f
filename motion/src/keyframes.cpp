#include "emotune/motion/keyframes.h"

#include <algorithm>
#include <stdexcept>

#include "emotune/motion/cubic_spline.h"

namespace emotune::motion {

Eigen::VectorXd frame_joint_errors(const Eigen::MatrixXd& a, const Eigen::MatrixXd& b) {
  const Eigen::Index J = a.cols() / 3;
  Eigen::VectorXd e = Eigen::VectorXd::Zero(a.rows());
  for (Eigen::Index j = 0; j < J; ++j) e += (a.middleCols<3>(3 * j) - b.middleCols<3>(3 * j)).rowwise().norm();
  return e / static_cast<double>(std::max<Eigen::Index>(J, 1));
}

Eigen::MatrixXd reconstruct_from_keyframes(const Eigen::MatrixXd& positions, const std::vector<int>& keyframes) {
  Eigen::VectorXd times(keyframes.size());
  Eigen::MatrixXd values(keyframes.size(), positions.cols());
  for (std::size_t k = 0; k < keyframes.size(); ++k) {
    times[k] = keyframes[k];
    values.row(k) = positions.row(keyframes[k]);
  }
  return CubicSpline(times, values).evaluate(Eigen::VectorXd::LinSpaced(positions.rows(), 0, positions.rows() - 1));
}

std::vector<int> select_keyframes(const Eigen::MatrixXd& positions, int q) {
  const int frames = static_cast<int>(positions.rows());
  if (q < 2 || frames < 2) throw InvalidArgument("select_keyframes: needs q >= 2 and at least 2 frames");
  std::vector<int> keys = {0, frames - 1};
  const int wanted = std::min(q, frames);
  while (static_cast<int>(keys.size()) < wanted) {
    const Eigen::VectorXd error = frame_joint_errors(positions, reconstruct_from_keyframes(positions, keys));
    int worst = -1;
    for (int f = 0; f < frames; ++f)
      if (!std::binary_search(keys.begin(), keys.end(), f) && (worst < 0 || error[f] > error[worst])) worst = f;
    keys.insert(std::upper_bound(keys.begin(), keys.end(), worst), worst);
  }
  return keys;
}

double mean_joint_error(const Eigen::MatrixXd& a, const Eigen::MatrixXd& b) {
  if (a.rows() != b.rows() || a.cols() != b.cols() || a.rows() == 0)
    throw InvalidArgument("mean_joint_error: needs two equal, non-empty frames x 3J matrices");
  return frame_joint_errors(a, b).mean();
}

}  // namespace emotune::motion
