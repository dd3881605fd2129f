// The dense-flow warp: D = 0 is exact, nothing outside the region changes, points land
// where asked, the flow never folds, every pixel type warps alike, border and tiny faces.
#include <gtest/gtest.h>

#include <opencv2/imgproc.hpp>

#include "emotune/face/face_editor.h"
#include "emotune/face/flow_warp.h"
#include "face_edit_support.h"

using namespace emotune;
using emotune::test::astronaut_image;
using emotune::test::astronaut_landmarks;
using emotune::test::synthetic_smile;

namespace {

// Pixels that differ between a and b, as a mask.
cv::Mat changed(const cv::Mat& a, const cv::Mat& b) {
  cv::Mat diff;
  cv::absdiff(a, b, diff);
  std::vector<cv::Mat> channels;
  cv::split(diff, channels);
  cv::Mat mask = cv::Mat::zeros(a.size(), CV_8U);
  for (const cv::Mat& c : channels) mask |= (c != 0);
  return mask;
}

bool outside_identical(const cv::Mat& a, const cv::Mat& b, const cv::Rect& region) {
  cv::Mat mask = changed(a, b);
  mask(region).setTo(0);
  return cv::countNonZero(mask) == 0;
}

FaceWarp smile_warp(const cv::Mat& image, double amount) {
  const Landmarks detected = astronaut_landmarks();
  return landmark_warp(detected, synthetic_smile(detected, amount), image.size());
}

}  // namespace

TEST(FlowWarp, ZeroChangeReturnsTheInputExactly) {
  const cv::Mat image = astronaut_image();
  ASSERT_FALSE(image.empty());
  const FaceWarp warp = smile_warp(image, 0.0);
  EXPECT_EQ(cv::norm(warp_faces(image, {warp}), image, cv::NORM_INF), 0);
  EXPECT_EQ(cv::countNonZero(coarse_backward_flow(warp, image.size(), {}).reshape(1)), 0);
}

TEST(FlowWarp, OnlyTheRegionChanges) {
  const cv::Mat image = astronaut_image();
  const FaceWarp warp = smile_warp(image, 2.0);
  const cv::Mat out = warp_faces(image, {warp});
  EXPECT_TRUE(outside_identical(image, out, warp.region));
  EXPECT_GT(cv::countNonZero(changed(image, out)), 100);
  // The region's own border rows/columns are the identity too (no seam).
  EXPECT_EQ(cv::norm(out(warp.region).row(0), image(warp.region).row(0), cv::NORM_INF), 0);
  EXPECT_EQ(cv::norm(out(warp.region).col(0), image(warp.region).col(0), cv::NORM_INF), 0);
}

TEST(FlowWarp, MovedPointsSampleTheirSources) {
  const cv::Mat image = astronaut_image();
  const FaceWarp warp = smile_warp(image, 2.0);
  const cv::Point2f origin(warp.region.tl());
  FlowWarpSettings exact;
  exact.spline_regularization = 0.0;  // an interpolating spline: each point exactly
  for (const FlowWarpSettings& settings : {exact, FlowWarpSettings{}}) {
    const cv::Mat flow = dense_flow(coarse_backward_flow(warp, image.size(), settings), warp.region.size());
    double total_error = 0;
    for (std::size_t i = 0; i < warp.target.size(); ++i) {
      const cv::Point2f t = warp.target[i] - origin;
      const cv::Vec2f f = flow.at<cv::Vec2f>(cvRound(t.y), cvRound(t.x));
      const cv::Point2f expected = warp.source[i] - warp.target[i];
      const double error = std::hypot(f[0] - expected.x, f[1] - expected.y);
      total_error += error;
      if (settings.spline_regularization == 0.0) {
        EXPECT_LT(error, 0.8) << "point " << i;
      }
    }
    // The default smoothing spline trades a little accuracy for fewer folds.
    EXPECT_LT(total_error / warp.target.size(), 0.5) << "regularization " << settings.spline_regularization;
  }
}

TEST(FlowWarp, NeverFoldsForStrongChanges) {
  const cv::Mat image = astronaut_image();
  for (double d = -3.0; d <= 3.0; d += 0.5) {
    for (double exaggeration : {1.0, 3.0}) {  // 3x: mouth corners move ~0.9 eye distances
      const FaceWarp warp = smile_warp(image, d * exaggeration);
      const cv::Mat flow = dense_flow(coarse_backward_flow(warp, image.size(), {}), warp.region.size());
      EXPECT_GT(min_flow_jacobian(flow), 0.05) << "D = " << d << " x" << exaggeration;
    }
  }
  // Random displacements of every inner point, up to half the eye distance.
  cv::RNG rng(7);
  const Landmarks detected = astronaut_landmarks();
  for (int trial = 0; trial < 10; ++trial) {
    Landmarks moved = detected;
    for (int i = 17; i < kLandmarkCount; ++i)
      moved[i] += cv::Point2f(rng.uniform(-18.f, 18.f), rng.uniform(-18.f, 18.f));
    const FaceWarp warp = landmark_warp(detected, moved, image.size());
    const cv::Mat flow = dense_flow(coarse_backward_flow(warp, image.size(), {}), warp.region.size());
    EXPECT_GT(min_flow_jacobian(flow), 0.05) << "trial " << trial;
  }
}

TEST(FlowWarp, AFoldIsDampedWhereItIsNotEverywhere) {
  // Two inner-lip points a pixel apart cross each other (a fold there), while the brows
  // move far from them: only the lips' neighbourhood may lose its motion.
  const cv::Mat image = astronaut_image();
  const Landmarks detected = astronaut_landmarks();
  Landmarks moved = detected;
  const cv::Point2f lips = 0.5f * (detected[62] + detected[66]);
  moved[62] = lips + cv::Point2f(0, 6);
  moved[66] = lips - cv::Point2f(0, 6);
  for (int i = 17; i <= 26; ++i) moved[i].y -= 8;  // brows up
  FlowWarpSettings exact;
  exact.spline_regularization = 0.0;
  const FaceWarp warp = landmark_warp(detected, moved, image.size());
  const cv::Mat flow = dense_flow(coarse_backward_flow(warp, image.size(), exact), warp.region.size());
  EXPECT_GT(min_flow_jacobian(flow), 0.05);
  const cv::Point2f origin(warp.region.tl());
  for (int i = 17; i <= 26; ++i) {
    const cv::Point2f t = moved[i] - origin;
    const cv::Vec2f f = flow.at<cv::Vec2f>(cvRound(t.y), cvRound(t.x));
    EXPECT_GT(f[1], 0.85 * 8) << "brow point " << i << " kept only " << f[1] << " of 8 px";
  }
}

TEST(FlowWarp, EveryPixelTypeWarpsAlike) {
  const cv::Mat bgr = astronaut_image();
  const FaceWarp warp = smile_warp(bgr, 2.0);
  const cv::Mat reference = warp_faces(bgr, {warp});
  cv::Mat grey, bgra;
  cv::cvtColor(bgr, grey, cv::COLOR_BGR2GRAY);
  cv::cvtColor(bgr, bgra, cv::COLOR_BGR2BGRA);
  bgra.forEach<cv::Vec4b>([](cv::Vec4b& p, const int* pos) { p[3] = static_cast<uchar>(pos[1] % 256); });
  for (const cv::Mat& eight : {grey, bgr, bgra}) {
    const cv::Mat out8 = warp_faces(eight, {warp});
    ASSERT_EQ(out8.type(), eight.type());
    EXPECT_TRUE(outside_identical(eight, out8, warp.region));
    cv::Mat sixteen, out16, back;
    eight.convertTo(sixteen, CV_16U, 257.0);
    out16 = warp_faces(sixteen, {warp});
    ASSERT_EQ(out16.type(), sixteen.type());
    EXPECT_TRUE(outside_identical(sixteen, out16, warp.region));
    out16.convertTo(back, eight.type(), 1.0 / 257.0);
    EXPECT_LE(cv::norm(back, out8, cv::NORM_INF), 1.0) << "16-bit result differs from 8-bit";
  }
  // Colour channels and alpha move together: the colour of the BGRA result is the BGR result.
  cv::Mat bgra_out = warp_faces(bgra, {warp}), colour;
  cv::cvtColor(bgra_out, colour, cv::COLOR_BGRA2BGR);
  EXPECT_EQ(cv::norm(colour, reference, cv::NORM_INF), 0);
}

TEST(FlowWarp, FacesCutByTheBorderAndTinyFaces) {
  const cv::Mat image = astronaut_image();
  const Landmarks detected = astronaut_landmarks();
  // Shift the face so its left half is outside the photo.
  Landmarks cut = detected, tiny = detected;
  const cv::Point2f centre = (detected[36] + detected[45]) * 0.5f;
  for (auto& p : cut) p -= cv::Point2f(centre.x, 0);
  for (auto& p : tiny) p = (p - centre) * 0.08f + cv::Point2f(40, 40);  // eye distance ~3 px
  for (const Landmarks& face : {cut, tiny}) {
    const FaceWarp warp = landmark_warp(face, synthetic_smile(face, 2.0), image.size());
    const cv::Mat out = warp_faces(image, {warp});
    ASSERT_EQ(out.size(), image.size());
    EXPECT_TRUE(outside_identical(image, out, warp.region));
    EXPECT_GT(min_flow_jacobian(dense_flow(coarse_backward_flow(warp, image.size(), {}), warp.region.size())), 0.05);
  }
}

TEST(FlowWarp, EdgeAwareInterpolatorKeepsTheSameGuarantees) {
  const cv::Mat image = astronaut_image();
  FlowWarpSettings edge_aware;
  edge_aware.interpolator = FlowInterpolator::kEdgeAware;
  const FaceWarp warp = smile_warp(image, 2.0);
  const cv::Mat out = warp_faces(image, {warp}, edge_aware);
  EXPECT_TRUE(outside_identical(image, out, warp.region));
  EXPECT_GT(cv::countNonZero(changed(image, out)), 100);
  const cv::Mat flow = dense_flow(coarse_backward_flow(warp, image.size(), edge_aware, image), warp.region.size());
  EXPECT_GT(min_flow_jacobian(flow), 0.05);
}

TEST(FlowWarp, VeryLargePhotosChangeOnlyTheFace) {
  // 24 MP, the sample face scaled 6x into it: the warp stays inside the face region.
  cv::Mat photo(4000, 6000, CV_8UC3, cv::Scalar(90, 120, 150));
  cv::randu(photo(cv::Rect(1000, 400, 1200, 1200)), 0, 255);
  Landmarks face = astronaut_landmarks();
  for (auto& p : face) p = p * 6.0f;
  const FaceWarp warp = landmark_warp(face, synthetic_smile(face, 1.5), photo.size());
  EXPECT_LT(warp.region.area(), photo.total() / 10);
  const cv::Mat out = warp_faces(photo, {warp});
  EXPECT_TRUE(outside_identical(photo, out, warp.region));
  EXPECT_GT(cv::countNonZero(changed(photo, out)), 1000);
}
