#pragma once
// Geometric face features from 68 landmarks (paper section 5): free functions.
//
// Thread safety: pure functions on values; safe to call from many threads at once.
// Every function taking landmarks throws InvalidArgument as face_frame does.
#include <array>

#include "emotune/core/types.h"
#include "emotune/face/landmark_detector.h"

namespace emotune {

// 49 inner points (ibug68::is_inner_point: iBUG 17-67 without the inner mouth corners 60
// and 64), grouped in four regions (the person's right brow + eye, left brow + eye, nose,
// mouth).
constexpr int kInnerPointCount = 49;
constexpr int kFaceFeatureDimension = 2 * kInnerPointCount;  // 98
constexpr int kPoseFeatureDimension = 2 * 17;                // jaw points 0-16: 34

// The landmark index of each feature point, in feature order (x at 2i, y at 2i+1).
// Both tables are constant for the life of the program.
const std::array<int, kInnerPointCount>& inner_landmark_indices();
// The region (0..3) of each feature point.
const std::array<int, kInnerPointCount>& inner_landmark_regions();

// The similarity frame that removes in-plane rotation and scale: the eye line (centre of
// points 36-41 to centre of 42-47) becomes the x axis, the eye distance becomes 1.
struct FaceFrame {
  double cos_angle = 1.0, sin_angle = 0.0;  // rotation of the eye line in the image
  double scale = 1.0;                       // eye distance in pixels (> 0)
  // image-space displacement -> frame-space displacement, and back
  cv::Point2d to_frame(const cv::Point2d& image_delta) const;
  cv::Point2d to_image(const cv::Point2d& frame_delta) const;
};
// Throws InvalidArgument if the eyes coincide (closer than 1e-6 px) or a landmark is not
// finite.
FaceFrame face_frame(const Landmarks& landmarks);

// 98 values: each inner point relative to its region's centroid, in the face frame.
Vector face_features(const Landmarks& landmarks);

// 34 values for pose clustering: jaw points 0-16 relative to the centroid of all 68
// points, in the face frame.
Vector pose_features(const Landmarks& landmarks);

// Maps a change of face features (98 values, e.g. f(s1) - f(s0)) back to image space for
// this face: returns `landmarks` with each inner point moved by its change rotated and
// scaled into the image. Jaw points and the inner mouth corners 60 and 64 stay put.
// requires: feature_change.size() == kFaceFeatureDimension (else InvalidArgument).
Landmarks apply_feature_change(const Landmarks& landmarks, const Vector& feature_change);

}  // namespace emotune
