#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <set>

#include "emotune/face/face_features.h"
#include "face_model_support.h"

namespace emotune {
namespace {

Landmarks similarity(const Landmarks& lm, double angle, double scale, cv::Point2f shift) {
  Landmarks out;
  const double c = std::cos(angle), s = std::sin(angle);
  for (int i = 0; i < kLandmarkCount; ++i)
    out[i] = cv::Point2f(static_cast<float>(scale * (c * lm[i].x - s * lm[i].y)) + shift.x,
                         static_cast<float>(scale * (s * lm[i].x + c * lm[i].y)) + shift.y);
  return out;
}

TEST(FaceFeatures, InnerPointsAreTheFortyNineOfTheDesign) {
  const auto& index = inner_landmark_indices();
  const std::set<int> points(index.begin(), index.end());
  EXPECT_EQ(points.size(), 49u);
  EXPECT_EQ(*points.begin(), 17);
  EXPECT_EQ(*points.rbegin(), 67);
  EXPECT_FALSE(points.count(60));
  EXPECT_FALSE(points.count(64));
  const auto& region = inner_landmark_regions();
  EXPECT_EQ(std::count(region.begin(), region.end(), 0), 11);
  EXPECT_EQ(std::count(region.begin(), region.end(), 1), 11);
  EXPECT_EQ(std::count(region.begin(), region.end(), 2), 9);
  EXPECT_EQ(std::count(region.begin(), region.end(), 3), 18);
}

TEST(FaceFeatures, RotationScaleAndShiftAreRemoved) {
  const Landmarks lm = test::mean_shape();
  const Vector x = face_features(lm);
  const Vector p = pose_features(lm);
  ASSERT_EQ(x.size(), kFaceFeatureDimension);
  ASSERT_EQ(p.size(), kPoseFeatureDimension);
  const Landmarks moved = similarity(lm, 0.4, 2.5, {30.0f, -12.0f});
  EXPECT_LT((face_features(moved) - x).cwiseAbs().maxCoeff(), 1e-4);
  EXPECT_LT((pose_features(moved) - p).cwiseAbs().maxCoeff(), 1e-4);
}

TEST(FaceFeatures, ASmileChangesTheMouthFeaturesOnly) {
  std::mt19937_64 rng(1);
  const Vector neutral = face_features(test::synthetic_face(0.0, 0.0, rng, 0.0));
  const Vector smiling = face_features(test::synthetic_face(1.0, 0.0, rng, 0.0));
  const auto& region = inner_landmark_regions();
  for (int i = 0; i < kInnerPointCount; ++i) {
    const double change = std::hypot(smiling[2 * i] - neutral[2 * i], smiling[2 * i + 1] - neutral[2 * i + 1]);
    if (region[i] != 3) {
      EXPECT_LT(change, 1e-6) << "point " << inner_landmark_indices()[i];
    }
  }
  EXPECT_GT((smiling - neutral).norm(), 0.01);
}

TEST(FaceFeatures, FeatureChangeMapsBackToTheImage) {
  // A change with zero mean in each region that leaves the eyes alone keeps the frame
  // and the region centroids, so the features change by exactly that amount.
  const Landmarks lm = similarity(test::mean_shape(), -0.3, 1.7, {5.0f, 9.0f});
  Vector change = Vector::Zero(kFaceFeatureDimension);
  const auto& index = inner_landmark_indices();
  int mouth_left = -1, mouth_right = -1;
  for (int i = 0; i < kInnerPointCount; ++i) {
    if (index[i] == 48) mouth_left = i;
    if (index[i] == 54) mouth_right = i;
  }
  change[2 * mouth_left] = -0.02;
  change[2 * mouth_right] = 0.02;
  change[2 * mouth_left + 1] = change[2 * mouth_right + 1] = -0.01;
  // balance the y change inside the mouth region
  int others = 0;
  for (int i = 0; i < kInnerPointCount; ++i) others += inner_landmark_regions()[i] == 3 && i != mouth_left && i != mouth_right;
  for (int i = 0; i < kInnerPointCount; ++i)
    if (inner_landmark_regions()[i] == 3 && i != mouth_left && i != mouth_right) change[2 * i + 1] = 0.02 / others;
  const Landmarks moved = apply_feature_change(lm, change);
  EXPECT_LT((face_features(moved) - face_features(lm) - change).cwiseAbs().maxCoeff(), 1e-5);
  for (int i = 0; i <= 16; ++i) EXPECT_EQ(moved[i], lm[i]) << "jaw point " << i;
  EXPECT_EQ(moved[60], lm[60]);
  EXPECT_EQ(moved[64], lm[64]);
  EXPECT_EQ(apply_feature_change(lm, Vector::Zero(kFaceFeatureDimension)), lm);
}

TEST(FaceFeatures, DegenerateLandmarksAreRefused) {
  Landmarks lm{};
  EXPECT_THROW(face_features(lm), emotune::InvalidArgument);
  lm = test::mean_shape();
  lm[3].x = std::nanf("");
  EXPECT_THROW(pose_features(lm), emotune::InvalidArgument);
  EXPECT_THROW(apply_feature_change(test::mean_shape(), Vector::Zero(5)), emotune::InvalidArgument);
}

}  // namespace
}  // namespace emotune
