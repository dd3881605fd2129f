#include "emotune/face/face_features.h"

#include <cmath>

#include "emotune/face/ibug68.h"

namespace emotune {

namespace {
using ibug68::Range;

// Regions: 0 = right brow + eye, 1 = left brow + eye, 2 = nose, 3 = the lips.
int region_of(int landmark) {
  using namespace ibug68;
  if (kRightBrow.contains(landmark) || kRightEye.contains(landmark)) return 0;
  if (kLeftBrow.contains(landmark) || kLeftEye.contains(landmark)) return 1;
  if (kNose.contains(landmark)) return 2;
  return 3;
}

struct InnerPoints {
  std::array<int, kInnerPointCount> index{}, region{};
  InnerPoints() {
    int n = 0;
    for (int i = 0; i < kLandmarkCount; ++i) {
      if (!ibug68::is_inner_point(i)) continue;
      index[n] = i;
      region[n] = region_of(i);
      ++n;
    }
  }
};
const InnerPoints& inner_points() {
  static const InnerPoints points;
  return points;
}

cv::Point2d mean_of(const Landmarks& lm, Range range) {
  cv::Point2d sum(0, 0);
  for (int i = range.first; i <= range.last; ++i) sum += cv::Point2d(lm[i]);
  return sum / double(range.size());
}
}  // namespace

const std::array<int, kInnerPointCount>& inner_landmark_indices() { return inner_points().index; }
const std::array<int, kInnerPointCount>& inner_landmark_regions() { return inner_points().region; }

cv::Point2d FaceFrame::to_frame(const cv::Point2d& d) const {
  return {(cos_angle * d.x + sin_angle * d.y) / scale, (-sin_angle * d.x + cos_angle * d.y) / scale};
}

cv::Point2d FaceFrame::to_image(const cv::Point2d& d) const {
  return {scale * (cos_angle * d.x - sin_angle * d.y), scale * (sin_angle * d.x + cos_angle * d.y)};
}

FaceFrame face_frame(const Landmarks& landmarks) {
  for (const auto& p : landmarks)
    if (!std::isfinite(p.x) || !std::isfinite(p.y)) throw InvalidArgument("face_frame: non-finite landmark");
  const cv::Point2d eye_line = mean_of(landmarks, ibug68::kLeftEye) - mean_of(landmarks, ibug68::kRightEye);
  const double distance = std::hypot(eye_line.x, eye_line.y);
  if (!(distance > 1e-6)) throw InvalidArgument("face_frame: the eye centres coincide");
  FaceFrame frame;
  frame.scale = distance;
  frame.cos_angle = eye_line.x / distance;
  frame.sin_angle = eye_line.y / distance;
  return frame;
}

Vector face_features(const Landmarks& landmarks) {
  const FaceFrame frame = face_frame(landmarks);
  const InnerPoints& inner = inner_points();
  std::array<cv::Point2d, 4> centroid{};
  std::array<int, 4> count{};
  for (int i = 0; i < kInnerPointCount; ++i) {
    centroid[inner.region[i]] += cv::Point2d(landmarks[inner.index[i]]);
    ++count[inner.region[i]];
  }
  for (int r = 0; r < 4; ++r) centroid[r] /= double(count[r]);
  Vector x(kFaceFeatureDimension);
  for (int i = 0; i < kInnerPointCount; ++i) {
    const cv::Point2d p = frame.to_frame(cv::Point2d(landmarks[inner.index[i]]) - centroid[inner.region[i]]);
    x[2 * i] = p.x;
    x[2 * i + 1] = p.y;
  }
  return x;
}

Vector pose_features(const Landmarks& landmarks) {
  const FaceFrame frame = face_frame(landmarks);
  const cv::Point2d centre = mean_of(landmarks, Range{0, kLandmarkCount - 1});
  Vector x(kPoseFeatureDimension);
  for (int i = ibug68::kJaw.first; i <= ibug68::kJaw.last; ++i) {
    const cv::Point2d p = frame.to_frame(cv::Point2d(landmarks[i]) - centre);
    x[2 * i] = p.x;
    x[2 * i + 1] = p.y;
  }
  return x;
}

Landmarks apply_feature_change(const Landmarks& landmarks, const Vector& feature_change) {
  if (feature_change.size() != kFaceFeatureDimension)
    throw InvalidArgument("apply_feature_change: expected 98 feature values");
  const FaceFrame frame = face_frame(landmarks);
  const InnerPoints& inner = inner_points();
  Landmarks moved = landmarks;
  for (int i = 0; i < kInnerPointCount; ++i) {
    const cv::Point2d d = frame.to_image({feature_change[2 * i], feature_change[2 * i + 1]});
    moved[inner.index[i]] += cv::Point2f(static_cast<float>(d.x), static_cast<float>(d.y));
  }
  return moved;
}

}  // namespace emotune
