#include "emotune/motion/motion_features.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "emotune/motion/cubic_spline.h"

namespace emotune::motion {

Matrix keyframe_features(const Matrix& positions, const std::vector<int>& keyframes, double frame_rate) {
  const Eigen::Index D = positions.cols();
  Matrix features = Matrix::Zero(static_cast<Eigen::Index>(keyframes.size()), 2 * D);
  for (std::size_t k = 0; k < keyframes.size(); ++k) {
    features.row(k).head(D) = positions.row(keyframes[k]);
    if (k == 0) continue;
    const double dt = (keyframes[k] - keyframes[k - 1]) / frame_rate;
    features.row(k).tail(D) = (positions.row(keyframes[k]) - positions.row(keyframes[k - 1])) / dt;
  }
  return features;
}

Vector motion_vector(const Matrix& features, const emotune::Pca* pca) {
  const Matrix rows = pca ? pca->project(features) : features;
  Vector v(rows.size());
  for (Eigen::Index k = 0; k < rows.rows(); ++k) v.segment(k * rows.cols(), rows.cols()) = rows.row(k).transpose();
  return v;
}

Matrix keyframe_features_from_vector(const Vector& vector, int q, const emotune::Pca* pca) {
  if (q <= 0 || vector.size() % q != 0) throw std::invalid_argument("motion vector length is not a multiple of q");
  const Eigen::Index width = vector.size() / q;
  Matrix rows(q, width);
  for (int k = 0; k < q; ++k) rows.row(k) = vector.segment(k * width, width).transpose();
  return pca ? pca->reconstruct(rows) : rows;
}

DecodedKeyframes decode_keyframes(const Matrix& features, double min_duration) {
  const Eigen::Index q = features.rows();
  const Eigen::Index D = features.cols() / 2;
  DecodedKeyframes keys;
  keys.poses = features.leftCols(D);
  keys.times = Vector::Zero(q);
  for (Eigen::Index k = 1; k < q; ++k) {
    const Vector step = (keys.poses.row(k) - keys.poses.row(k - 1)).transpose();
    const Vector velocity = features.row(k).tail(D).transpose();
    const double vv = velocity.squaredNorm();
    const double duration = vv > 1e-12 ? velocity.dot(step) / vv : min_duration;
    keys.times[k] = keys.times[k - 1] + std::max(duration, min_duration);
  }
  return keys;
}

Matrix frames_from_keyframes(const DecodedKeyframes& keys, double frame_rate) {
  const double end = keys.times[keys.times.size() - 1];
  const int frames = static_cast<int>(std::floor(end * frame_rate + 1e-9)) + 1;
  return CubicSpline(keys.times, keys.poses).evaluate(Vector::LinSpaced(frames, 0.0, (frames - 1) / frame_rate));
}

}  // namespace emotune::motion
