#include "emotune/motion/keyframe_registration.h"

#include <algorithm>
#include <stdexcept>

#include "emotune/core/parallel.h"
#include "emotune/motion/dynamic_time_warping.h"
#include "emotune/motion/keyframes.h"

namespace emotune::motion {

Matrix root_relative_poses(const Matrix& positions, int root) {
  Matrix relative = positions;
  for (Eigen::Index j = 0; j < positions.cols() / 3; ++j) {
    relative.col(3 * j) -= positions.col(3 * root);
    relative.col(3 * j + 2) -= positions.col(3 * root + 2);
  }
  return relative;
}

int medoid_by_dtw(const std::vector<Matrix>& poses, int jobs) {
  if (poses.empty()) throw InvalidArgument("medoid_by_dtw: no motions");
  const std::size_t n = poses.size();
  std::vector<std::pair<std::size_t, std::size_t>> pairs;
  for (std::size_t a = 0; a < n; ++a)
    for (std::size_t b = a + 1; b < n; ++b) pairs.emplace_back(a, b);
  std::vector<double> cost(pairs.size());
  emotune::parallel_for(pairs.size(), jobs,
                        [&](std::size_t p) { cost[p] = dtw_mean_joint_error(poses[pairs[p].first], poses[pairs[p].second]); });
  std::vector<double> total(n, 0.0);
  for (std::size_t p = 0; p < pairs.size(); ++p) total[pairs[p].first] += cost[p], total[pairs[p].second] += cost[p];
  return static_cast<int>(std::min_element(total.begin(), total.end()) - total.begin());
}

std::vector<int> matched_frames(const Matrix& reference_poses, const Matrix& poses) {
  const int frames = static_cast<int>(poses.rows());
  std::vector<int> first(reference_poses.rows(), frames), last(reference_poses.rows(), -1);
  for (const auto& [r, t] : dtw_path(reference_poses, poses)) first[r] = std::min(first[r], t), last[r] = std::max(last[r], t);
  std::vector<int> matched(first.size());
  for (std::size_t r = 0; r < first.size(); ++r) matched[r] = (first[r] + last[r]) / 2;
  return matched;
}

std::vector<int> registered_keyframes(const std::vector<int>& matched, const std::vector<int>& reference_keys,
                                      int frames) {
  const int q = static_cast<int>(reference_keys.size());
  if (q < 2 || frames < q)
    throw InvalidArgument("registered_keyframes: " + std::to_string(q) + " keyframes need at least as many frames, not " +
                                std::to_string(frames));
  std::vector<int> keys(q);
  for (int k = 0; k < q; ++k) keys[k] = matched.at(reference_keys[k]);
  keys.front() = 0;
  keys.back() = frames - 1;
  // Strictly increasing, with room left for the keyframes after each one.
  for (int k = 1; k < q; ++k) keys[k] = std::clamp(keys[k], keys[k - 1] + 1, frames - (q - k));
  return keys;
}

std::vector<int> select_common_keyframes(const std::vector<const Matrix*>& positions,
                                         const std::vector<std::vector<int>>& matched, int q) {
  if (positions.empty() || positions.size() != matched.size() || q < 2)
    throw InvalidArgument("select_common_keyframes: needs takes, their matched frames and q >= 2");
  const int reference_frames = static_cast<int>(matched[0].size());
  int wanted = std::min(q, reference_frames);
  for (const Matrix* p : positions) wanted = std::min(wanted, static_cast<int>(p->rows()));
  std::vector<int> keys = {0, reference_frames - 1};
  while (static_cast<int>(keys.size()) < wanted) {
    // error[r]: the takes' mean reconstruction error at the frames matched to reference frame r.
    std::vector<Eigen::VectorXd> take_error(positions.size());
    emotune::parallel_for(positions.size(), 0, [&](std::size_t t) {
      const Matrix& p = *positions[t];
      take_error[t] = frame_joint_errors(
          p, reconstruct_from_keyframes(p, registered_keyframes(matched[t], keys, static_cast<int>(p.rows()))));
    });
    Eigen::VectorXd error = Eigen::VectorXd::Zero(reference_frames);
    for (std::size_t t = 0; t < positions.size(); ++t)
      for (int r = 0; r < reference_frames; ++r) error[r] += take_error[t][matched[t][r]];
    int worst = -1;
    for (int r = 0; r < reference_frames; ++r)
      if (!std::binary_search(keys.begin(), keys.end(), r) && (worst < 0 || error[r] > error[worst])) worst = r;
    keys.insert(std::upper_bound(keys.begin(), keys.end(), worst), worst);
  }
  return keys;
}

}  // namespace emotune::motion
