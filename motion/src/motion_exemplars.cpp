#include "emotune/motion/motion_exemplars.h"

#include <algorithm>
#include <cmath>
#include <map>
#include <numeric>
#include <string>

#include "emotune/core/parallel.h"
#include "emotune/motion/dynamic_time_warping.h"
#include "emotune/motion/keyframe_registration.h"

namespace emotune::motion {

namespace {
// Per quantity whether it is positive in every motion (the others are left out of distances).
std::vector<bool> usable_quantities(const std::vector<MotionMetrics>& metrics) {
  std::vector<bool> usable(kExpressivenessQuantities, true);
  for (const MotionMetrics& m : metrics)
    for (int q = 0; q < kExpressivenessQuantities; ++q)
      if (!(expressiveness_quantity(m, q) > 0)) usable[q] = false;
  return usable;
}

// The sum over the usable quantities of the squared log ratio of `m`'s to `mean`'s.
double metric_distance(const MotionMetrics& m, const MotionMetrics& mean, const std::vector<bool>& usable) {
  double distance = 0.0;
  for (int q = 0; q < kExpressivenessQuantities; ++q)
    if (usable[q]) distance += std::pow(std::log(expressiveness_quantity(m, q) / expressiveness_quantity(mean, q)), 2);
  return distance;
}

// The largest |log ratio| of a usable quantity of `m` to `mean`'s.
double worst_log_ratio(const MotionMetrics& m, const MotionMetrics& mean, const std::vector<bool>& usable) {
  double worst = 0.0;
  for (int q = 0; q < kExpressivenessQuantities; ++q)
    if (usable[q]) worst = std::max(worst, std::abs(std::log(expressiveness_quantity(m, q) / expressiveness_quantity(mean, q))));
  return worst;
}
}  // namespace

std::size_t metric_medoid(const std::vector<MotionMetrics>& metrics) {
  if (metrics.empty()) throw InvalidArgument("metric_medoid: no motion");
  const MotionMetrics mean = mean_metrics(metrics);
  const std::vector<bool> usable = usable_quantities(metrics);
  std::size_t best = 0;
  double best_distance = INFINITY;
  for (std::size_t i = 0; i < metrics.size(); ++i)
    if (const double distance = metric_distance(metrics[i], mean, usable); distance < best_distance)
      best = i, best_distance = distance;
  return best;
}

namespace {
// Seconds over which a take is averaged to tell its drift from its movement.
constexpr double kDriftWindow = 1.0;

// `x` (frames x columns) averaged over 2 half + 1 frames about each frame (fewer at the ends).
Matrix moving_average(const Matrix& x, Eigen::Index half) {
  const Eigen::Index n = x.rows();
  Matrix sums = Matrix::Zero(n + 1, x.cols());
  for (Eigen::Index f = 0; f < n; ++f) sums.row(f + 1) = sums.row(f) + x.row(f);
  Matrix out(n, x.cols());
  for (Eigen::Index f = 0; f < n; ++f) {
    const Eigen::Index first = std::max<Eigen::Index>(0, f - half), last = std::min(n - 1, f + half);
    out.row(f) = (sums.row(last + 1) - sums.row(first)) / static_cast<double>(last - first + 1);
  }
  return out;
}

// `medoid`'s positions (metres) with their drift, the average over kDriftWindow about
// each frame, replaced by that of the class's mean in the medoid's time (each member
// registered to it by DTW of root-relative poses, the frames matched to each medoid frame
// averaged): where a take's hips wander or a walker drifts sideways, and how it holds
// its arms on average, no strength predicts, and the class's mean is nearer an unseen
// take; what the take does within a second (its cycles, steps and sway) stays its own.
Matrix with_class_drift(const Motion& medoid, const std::vector<const Motion*>& members, int root) {
  const Matrix own = medoid.positions * medoid.metres_per_unit;
  const Matrix own_poses = root_relative_poses(own, root);
  std::vector<Matrix> aligned(members.size());
  emotune::parallel_for(members.size(), 0, [&](std::size_t k) {
    const Matrix x = members[k]->positions * members[k]->metres_per_unit;
    Matrix sum = Matrix::Zero(own.rows(), own.cols());
    Vector count = Vector::Zero(own.rows());
    for (const auto& [i, j] : dtw_path(own_poses, root_relative_poses(x, root))) sum.row(i) += x.row(j), count[i] += 1;
    aligned[k] = sum.array().colwise() / count.array();
  });
  Matrix mean = Matrix::Zero(own.rows(), own.cols());
  for (const Matrix& a : aligned) mean += a / static_cast<double>(aligned.size());
  const Eigen::Index half = std::max<Eigen::Index>(1, std::lround(0.5 * kDriftWindow * medoid.frame_rate));
  return own + moving_average(mean, half) - moving_average(own, half);
}
}  // namespace

MotionExemplars motion_exemplars(const std::vector<Take>& takes, const std::vector<int>& selected,
                                 const Vector& strengths, const std::vector<int>& levels, int root,
                                 const std::function<void(Matrix&)>& finish) {
  if (selected.empty() || strengths.size() != static_cast<Eigen::Index>(selected.size()) ||
      levels.size() != selected.size())
    throw InvalidArgument("motion_exemplars: " + std::to_string(selected.size()) + " takes, " +
                          std::to_string(strengths.size()) + " strengths, " + std::to_string(levels.size()) +
                          " levels");
  std::map<int, std::vector<std::size_t>> by_level;
  for (std::size_t k = 0; k < selected.size(); ++k) by_level[levels[k]].push_back(k);
  MotionExemplars out;
  for (const auto& [level, members] : by_level) {
    std::vector<MotionMetrics> metrics;
    std::vector<const Motion*> members_motion;
    double strength = 0.0;
    for (std::size_t k : members) {
      members_motion.push_back(&takes[selected[k]].motion);
      metrics.push_back(motion_metrics(*members_motion.back()));
      strength += strengths[static_cast<Eigen::Index>(k)] / static_cast<double>(members.size());
    }
    const MotionMetrics mean = mean_metrics(metrics);
    const std::vector<bool> usable = usable_quantities(metrics);
    // The candidates nearest the means as they are, each judged as it will play.
    std::vector<std::size_t> order(members.size());
    std::iota(order.begin(), order.end(), 0);
    std::stable_sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) {
      return metric_distance(metrics[a], mean, usable) < metric_distance(metrics[b], mean, usable);
    });
    order.resize(std::min(order.size(), kExemplarCandidates));
    Matrix kept;
    double kept_off = INFINITY, kept_error = INFINITY;
    for (std::size_t c : order) {
      const Motion& take = *members_motion[c];
      Matrix drifted = with_class_drift(take, members_motion, root);
      Matrix played = drifted;
      if (finish) finish(played);
      Motion as_played = take;
      as_played.metres_per_unit = 1.0;
      as_played.positions = played;
      // Within the tolerance all are alike: then the nearest the class's takes wins.
      const double off =
          std::max(worst_log_ratio(motion_metrics(as_played), mean, usable), std::log1p(kExemplarTolerance));
      std::vector<double> errors(members_motion.size());
      emotune::parallel_for(members_motion.size(), 0, [&](std::size_t k) {
        errors[k] = dtw_mean_joint_error(played, members_motion[k]->positions * members_motion[k]->metres_per_unit);
      });
      const double error = std::accumulate(errors.begin(), errors.end(), 0.0);
      if (off < kept_off || (off == kept_off && error < kept_error))
        kept = std::move(drifted), kept_off = off, kept_error = error;
    }
    Exemplar e;
    e.strength = strength;
    e.positions = (kept * 1e6).array().round() / 1e6;
    out.takes.push_back(std::move(e));
  }
  std::stable_sort(out.takes.begin(), out.takes.end(),
                   [](const Exemplar& a, const Exemplar& b) { return a.strength < b.strength; });
  for (std::size_t k = 0; k + 1 < out.takes.size(); ++k)
    out.registration.push_back(dtw_path(root_relative_poses(out.takes[k].positions, root),
                                        root_relative_poses(out.takes[k + 1].positions, root)));
  return out;
}

namespace {
// positions smoothed by the binomial filter [1 2 1] / 4 along the frames (the ends kept):
// what a motion is without its frame-to-frame jitter (gain 0.96 at 2 Hz, 0 at the Nyquist
// rate of a 30 fps take).
Matrix smoothed(const Matrix& positions) {
  Matrix out = positions;
  for (Eigen::Index f = 1; f + 1 < positions.rows(); ++f)
    out.row(f) = 0.25 * positions.row(f - 1) + 0.5 * positions.row(f) + 0.25 * positions.row(f + 1);
  return out;
}

// The blend of `a` and `b` at weight w (0: a, 1: b) along their registration `path`:
// the path's point p is at time (1 - w) i_p + w j_p (frames) with the pose
// (1 - w) a_i + w b_j, and the frames sample that curve at whole frame times. A step of
// the path advances one take or both, so the time strictly increases for 0 < w < 1; at
// w = 0 or 1, where it stalls, the last point of a stall is the take's frame itself.
// The takes' jitter (what smoothed() takes off) is not interpolated but taken from the
// nearest point, weighted sqrt(1 - w) and sqrt(w): interpolating between frames at a
// fraction smooths it away, and uncorrelated jitter blended linearly cancels, which made
// a standing foot, which moves by little else, slower between two takes than in either.
Matrix blend_along(const Matrix& a, const Matrix& b, const std::vector<std::pair<int, int>>& path, double w) {
  const Matrix smooth_a = smoothed(a), smooth_b = smoothed(b);
  const std::size_t P = path.size();
  std::vector<double> time(P);
  for (std::size_t p = 0; p < P; ++p) time[p] = (1 - w) * path[p].first + w * path[p].second;
  const auto smooth = [&](std::size_t p) -> Eigen::RowVectorXd {
    return (1 - w) * smooth_a.row(path[p].first) + w * smooth_b.row(path[p].second);
  };
  const auto jitter = [&](std::size_t p) -> Eigen::RowVectorXd {
    const int i = path[p].first, j = path[p].second;
    return std::sqrt(1 - w) * (a.row(i) - smooth_a.row(i)) + std::sqrt(w) * (b.row(j) - smooth_b.row(j));
  };
  const double span = time.back();
  const Eigen::Index n = static_cast<Eigen::Index>(std::lround(span)) + 1;
  Matrix out(n, a.cols());
  std::size_t p = 0;
  for (Eigen::Index f = 0; f < n; ++f) {
    const double t = n > 1 ? span * static_cast<double>(f) / static_cast<double>(n - 1) : 0.0;
    while (p + 1 < P && time[p + 1] <= t) ++p;
    if (p + 1 == P) {
      out.row(f) = smooth(p) + jitter(p);
      continue;
    }
    const double u = std::clamp((t - time[p]) / (time[p + 1] - time[p]), 0.0, 1.0);
    out.row(f) = (1 - u) * smooth(p) + u * smooth(p + 1) + jitter(u < 0.5 ? p : p + 1);
  }
  return out;
}


}  // namespace

Matrix blend_exemplars(const MotionExemplars& exemplars, double strength) {
  const std::vector<Exemplar>& takes = exemplars.takes;
  if (takes.empty()) throw InvalidArgument("blend_exemplars: no exemplar");
  if (exemplars.registration.size() + 1 != takes.size())
    throw InvalidArgument("blend_exemplars: " + std::to_string(takes.size()) + " exemplars need " +
                          std::to_string(takes.size() - 1) + " registrations, not " +
                          std::to_string(exemplars.registration.size()));
  if (!(strength > takes.front().strength)) return takes.front().positions;
  if (!(strength < takes.back().strength)) return takes.back().positions;
  std::size_t k = 0;
  while (takes[k + 1].strength < strength) ++k;
  const double span = takes[k + 1].strength - takes[k].strength;
  const double w = span > 0 ? (strength - takes[k].strength) / span : 1.0;
  return blend_along(takes[k].positions, takes[k + 1].positions, exemplars.registration[k], w);
}

Matrix played_faster(const Matrix& positions, double rate) {
  const Eigen::Index from = positions.rows();
  if (from < 2 || !(rate > 0) || rate == 1.0) return positions;
  const Eigen::Index n = std::max<Eigen::Index>(2, std::lround((from - 1) / rate) + 1);
  Matrix out(n, positions.cols());
  for (Eigen::Index f = 0; f < n; ++f) {
    const double u = static_cast<double>(f) * (from - 1) / (n - 1);
    const Eigen::Index a = std::min(static_cast<Eigen::Index>(u), from - 1), b = std::min(a + 1, from - 1);
    out.row(f) = (1 - (u - a)) * positions.row(a) + (u - a) * positions.row(b);
  }
  return out;
}

}  // namespace emotune::motion
