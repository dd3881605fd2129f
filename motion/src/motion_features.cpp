#include "emotune/motion/motion_features.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

#include "emotune/motion/monotone_spline.h"

namespace emotune::motion {

Matrix keyframe_features(const Matrix& positions, const std::vector<int>& keyframes, double frame_rate, int root) {
  const Eigen::Index D = positions.cols();
  Matrix features = Matrix::Zero(static_cast<Eigen::Index>(keyframes.size()), 2 * D);
  for (std::size_t k = 0; k < keyframes.size(); ++k) {
    const double root_x = positions(keyframes[k], 3 * root), root_z = positions(keyframes[k], 3 * root + 2);
    for (Eigen::Index j = 0; j < D / 3; ++j) {
      features(k, 3 * j) = positions(keyframes[k], 3 * j) - root_x;
      features(k, 3 * j + 1) = positions(keyframes[k], 3 * j + 1);
      features(k, 3 * j + 2) = positions(keyframes[k], 3 * j + 2) - root_z;
    }
    if (k == 0) continue;
    const double dt = (keyframes[k] - keyframes[k - 1]) / frame_rate;
    features.row(k).tail(D) = (positions.row(keyframes[k]) - positions.row(keyframes[k - 1])) / dt;
  }
  return features;
}

Vector motion_statistics(const Matrix& positions, double frame_rate, int root) {
  const Eigen::Index n = positions.rows(), J = positions.cols() / 3;
  Matrix relative = positions;
  for (Eigen::Index j = 0; j < J; ++j) {
    relative.col(3 * j) -= positions.col(3 * root);
    relative.col(3 * j + 2) -= positions.col(3 * root + 2);
  }
  Vector stats(7 * J);
  for (Eigen::Index j = 0; j < J; ++j) {
    const auto p = positions.middleCols<3>(3 * j);
    stats[j] = n > 1 ? (p.bottomRows(n - 1) - p.topRows(n - 1)).rowwise().norm().mean() * frame_rate : 0.0;
  }
  const Vector mean = relative.colwise().mean().transpose();
  stats.segment(J, 3 * J) = mean;
  stats.tail(3 * J) = ((relative.rowwise() - mean.transpose()).colwise().squaredNorm() / n).cwiseSqrt().transpose();
  return stats;
}

Vector motion_vector(const Matrix& features, const emotune::Pca* pca) {
  const Matrix rows = pca ? pca->project(features) : features;
  Vector v(rows.size());
  for (Eigen::Index k = 0; k < rows.rows(); ++k) v.segment(k * rows.cols(), rows.cols()) = rows.row(k).transpose();
  return v;
}

Matrix keyframe_features_from_vector(const Vector& vector, int q, const emotune::Pca* pca) {
  if (q <= 0 || vector.size() % q != 0) throw InvalidArgument("motion vector length is not a multiple of q");
  const Eigen::Index width = vector.size() / q;
  Matrix rows(q, width);
  for (int k = 0; k < q; ++k) rows.row(k) = vector.segment(k * width, width).transpose();
  return pca ? pca->reconstruct(rows) : rows;
}

namespace {
// The velocity of keyframe k relative to the root's horizontal velocity.
Vector root_relative_velocity(const Matrix& features, Eigen::Index k, int root) {
  const Eigen::Index D = features.cols() / 2;
  Vector velocity = features.row(k).tail(D).transpose();
  const double vx = velocity[3 * root], vz = velocity[3 * root + 2];
  for (Eigen::Index j = 0; j < D / 3; ++j) velocity[3 * j] -= vx, velocity[3 * j + 2] -= vz;
  return velocity;
}
}  // namespace

Vector keyframe_durations(const Matrix& features, double min_duration, int root, double max_speed) {
  const Eigen::Index q = features.rows(), D = features.cols() / 2;
  Vector durations = Vector::Zero(q);
  for (Eigen::Index k = 1; k < q; ++k) {
    const Vector step = (features.row(k).head(D) - features.row(k - 1).head(D)).transpose();
    const Vector velocity = root_relative_velocity(features, k, root);
    const double vv = velocity.squaredNorm();
    double largest_step = 0.0;
    for (Eigen::Index j = 0; j < D / 3; ++j) largest_step = std::max(largest_step, step.segment<3>(3 * j).norm());
    durations[k] = std::max({vv > 1e-12 ? velocity.dot(step) / vv : min_duration, min_duration,
                             largest_step / max_speed});
  }
  return durations;
}

DecodedKeyframes place_keyframes(const Matrix& features, const Vector& durations, int root) {
  const Eigen::Index q = features.rows(), D = features.cols() / 2;
  DecodedKeyframes keys;
  keys.poses = features.leftCols(D);
  keys.times = Vector::Zero(q);
  double root_x = 0.0, root_z = 0.0;  // the root's horizontal path, starting at the origin
  for (Eigen::Index k = 1; k < q; ++k) {
    keys.times[k] = keys.times[k - 1] + durations[k];
    root_x += features(k, D + 3 * root) * durations[k];
    root_z += features(k, D + 3 * root + 2) * durations[k];
    for (Eigen::Index j = 0; j < D / 3; ++j) keys.poses(k, 3 * j) += root_x, keys.poses(k, 3 * j + 2) += root_z;
  }
  return keys;
}

DecodedKeyframes decode_keyframes(const Matrix& features, double min_duration, int root, double max_speed) {
  return place_keyframes(features, keyframe_durations(features, min_duration, root, max_speed), root);
}

Matrix frames_from_keyframes(const DecodedKeyframes& keys, double frame_rate) {
  const double end = keys.times[keys.times.size() - 1];
  // A damaged model can ask for any length; the frame count must stay an int. (Training
  // meets candidates of some 2 million frames, which its selection then rejects.)
  constexpr double kMostFrames = 1 << 22;
  if (!(end >= 0 && frame_rate > 0 && end * frame_rate <= kMostFrames))
    throw InvalidArgument("frames_from_keyframes: a motion of " + std::to_string(end) + " s at " +
                          std::to_string(frame_rate) + " frames/s (at most 2^22 frames)");
  const int frames = static_cast<int>(std::floor(end * frame_rate + 1e-9)) + 1;
  return MonotoneSpline(keys.times, keys.poses).evaluate(Vector::LinSpaced(frames, 0.0, (frames - 1) / frame_rate));
}

}  // namespace emotune::motion
