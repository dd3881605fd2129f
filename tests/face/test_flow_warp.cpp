// The dense-flow warp: D = 0 is exact, nothing outside the region changes, points land
// where asked, the flow never folds, every pixel type warps alike, border and tiny faces,
// and the spline is OpenCV's thin-plate spline.
#include <algorithm>
#include <cmath>

#include <gtest/gtest.h>

#include <opencv2/imgproc.hpp>
#include <opencv2/shape/shape_transformer.hpp>

#include "emotune/face/face_editor.h"
#include "emotune/face/flow_warp.h"
#include "emotune/face/ibug68.h"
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
  exact.spline_regularization = 0.0;  // an interpolating spline: each point exactly ...
  exact.max_stretch = 0;              // ... where no stretch bound damps it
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
    for (int i = 17; i < kLandmarkCount; ++i) {
      const float dy = rng.uniform(-18.f, 18.f), dx = rng.uniform(-18.f, 18.f);  // sequenced: one order on every compiler
      moved[i] += cv::Point2f(dx, dy);
    }
    const FaceWarp warp = landmark_warp(detected, moved, image.size());
    const cv::Mat flow = dense_flow(coarse_backward_flow(warp, image.size(), {}), warp.region.size());
    EXPECT_GT(min_flow_jacobian(flow), 0.05) << "trial " << trial;
  }
}

// A mouth pulled open by half an eye distance: without a bound its inside would be
// magnified more than four times (smeared); the warp holds it to max_stretch.
TEST(FlowWarp, LocalStretchIsBounded) {
  const cv::Mat image = astronaut_image();
  const Landmarks detected = astronaut_landmarks();
  const float quarter = static_cast<float>(0.25 * face_frame(detected).scale);
  Landmarks moved = detected;
  for (const ibug68::FacingPair pair : ibug68::kInnerLipPairs) {
    moved[pair.upper].y -= quarter;
    moved[pair.lower].y += quarter;
  }
  const FaceWarp warp = landmark_warp(detected, moved, image.size());
  FlowWarpSettings unbounded;
  unbounded.max_stretch = 0;
  const auto stretch = [&](const FlowWarpSettings& settings) {
    return max_flow_stretch(dense_flow(coarse_backward_flow(warp, image.size(), settings), warp.region.size()));
  };
  const FlowWarpSettings bounded;
  EXPECT_GT(stretch(unbounded), 1.2 * bounded.max_stretch);
  EXPECT_LE(stretch(bounded), 1.1 * bounded.max_stretch);
  EXPECT_GT(min_flow_jacobian(dense_flow(coarse_backward_flow(warp, image.size(), bounded), warp.region.size())), 0.05);
}

// An open mouth widened by a fifth: the lips move, the teeth between them keep their size.
TEST(FlowWarp, TeethKeepTheirSizeWhenTheMouthWidens) {
  Landmarks detected = astronaut_landmarks();
  const double eye_distance = face_frame(detected).scale;
  const float half_open = static_cast<float>(0.15 * eye_distance);  // an opening of 0.3 eye distances
  for (const ibug68::FacingPair pair : ibug68::kInnerLipPairs) {
    const cv::Point2f middle = 0.5f * (detected[pair.upper] + detected[pair.lower]);
    detected[pair.upper] = middle - cv::Point2f(0, half_open);
    detected[pair.lower] = middle + cv::Point2f(0, half_open);
  }
  // Grey skin, two red teeth marks a tenth of the mouth's width either side of its middle.
  cv::Mat image(astronaut_image().size(), CV_8UC3, cv::Scalar(150, 150, 150));
  const cv::Point2f centre = 0.5f * (detected[62] + detected[66]);
  const float offset = 0.1f * static_cast<float>(cv::norm(detected[54] - detected[48]));
  for (float side : {-1.f, 1.f})
    cv::circle(image, centre + cv::Point2f(side * offset, 0), 2, cv::Scalar(0, 0, 255), cv::FILLED);
  Landmarks moved = detected;
  for (int i = ibug68::kMouth.first; i <= ibug68::kMouth.last; ++i)
    moved[i].x = centre.x + 1.2f * (detected[i].x - centre.x);
  const cv::Mat out = warp_faces(image, {landmark_warp(detected, moved, image.size())});
  // The marks' centroids left and right of the middle, after the warp.
  cv::Mat red;
  cv::inRange(out, cv::Scalar(0, 0, 128), cv::Scalar(100, 100, 255), red);
  cv::Moments left = cv::moments(red(cv::Rect(0, 0, cvRound(centre.x), red.rows)), true);
  cv::Moments right = cv::moments(red(cv::Rect(cvRound(centre.x), 0, red.cols - cvRound(centre.x), red.rows)), true);
  ASSERT_GT(left.m00, 0);
  ASSERT_GT(right.m00, 0);
  const double spacing = centre.x + right.m10 / right.m00 - left.m10 / left.m00;
  EXPECT_NEAR(spacing / (2 * offset), 1.0, 0.05) << "the mouth widened by 1.2";
  // A closed mouth gets no anchors: its lips are all there is to move.
  Landmarks closed = detected;
  for (const ibug68::FacingPair pair : ibug68::kInnerLipPairs)
    closed[pair.upper] = closed[pair.lower] = 0.5f * (detected[pair.upper] + detected[pair.lower]);
  EXPECT_EQ(landmark_warp(closed, closed, image.size()).source.size(), std::size_t{kLandmarkCount - 2});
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
  exact.max_stretch = 0;  // the fold is the subject: an exact spline stretches near the brows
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

namespace {

// OpenCV's thin-plate spline (the reference for flow_warp.cpp's own): the coarse flow of
// `warp` as coarse_backward_flow computes it with anchors_per_side = 2 (the region's four
// corners held fixed) before its ring and damping, at the `size` nodes the header gives.
cv::Mat opencv_spline_flow(const FaceWarp& warp, cv::Size size, double regularization) {
  const cv::Size region = warp.region.size();
  const float unit = 150.f / std::max(region.width, region.height);  // flow_warp.cpp's scale
  const cv::Point2f origin(warp.region.tl());
  const float w = static_cast<float>(region.width - 1), h = static_cast<float>(region.height - 1);
  std::vector<cv::Point2f> from, to;
  for (std::size_t i = 0; i < warp.target.size(); ++i) {
    from.push_back((warp.target[i] - origin) * unit);
    to.push_back((warp.source[i] - origin) * unit);
  }
  for (const cv::Point2f corner : {cv::Point2f(0, 0), cv::Point2f(w, 0), cv::Point2f(0, h), cv::Point2f(w, h)}) {
    from.push_back(corner * unit);
    to.push_back(corner * unit);
  }
  std::vector<cv::DMatch> matches;
  for (int i = 0; i < static_cast<int>(from.size()); ++i) matches.emplace_back(i, i, 0.f);
  auto tps = cv::createThinPlateSplineShapeTransformer(regularization);
  tps->estimateTransformation(from, to, matches);
  std::vector<cv::Point2f> nodes, sampled;
  for (int j = 0; j < size.height; ++j)
    for (int i = 0; i < size.width; ++i)
      nodes.emplace_back(static_cast<float>((i + 0.5) * region.width / size.width - 0.5) * unit,
                         static_cast<float>((j + 0.5) * region.height / size.height - 0.5) * unit);
  tps->applyTransformation(nodes, sampled);
  cv::Mat flow(size, CV_32FC2);
  for (std::size_t k = 0; k < nodes.size(); ++k)
    flow.at<cv::Vec2f>(static_cast<int>(k)) = cv::Vec2f((sampled[k] - nodes[k]) / unit);
  return flow;
}

// The largest difference between the spline flow and OpenCV's, over the nodes inside the
// ring (which coarse_backward_flow sets to zero), damping off.
double spline_difference(const FaceWarp& warp, cv::Size image_size, double regularization) {
  FlowWarpSettings settings;
  settings.anchors_per_side = 2;
  settings.min_jacobian = -1e9;
  settings.max_stretch = 0;
  settings.spline_regularization = regularization;
  const cv::Mat flow = coarse_backward_flow(warp, image_size, settings);
  const cv::Mat reference = opencv_spline_flow(warp, flow.size(), regularization);
  const cv::Rect inner(1, 1, flow.cols - 2, flow.rows - 2);
  EXPECT_GT(cv::norm(reference(inner), cv::NORM_INF), 0.1) << "a comparison of flows that do not move";
  return cv::norm(flow(inner), reference(inner), cv::NORM_INF);
}

}  // namespace

TEST(FlowWarp, SplineIsOpenCvsThinPlateSpline) {
  const cv::Mat image = astronaut_image();
  for (double amount : {-2.0, 1.0, 3.0}) {
    const FaceWarp warp = smile_warp(image, amount);
    for (double regularization : {0.0, 30.0})
      EXPECT_LT(spline_difference(warp, image.size(), regularization), 0.01)
          << "smile " << amount << ", regularization " << regularization;
  }
  // Random control sets away from the region's corners (which hold the anchors), moving
  // as faces do: smoothly (two random bumps of up to 6 px), or the face's own landmarks
  // jittered by up to 3 px and smiling.
  cv::RNG rng(11);
  for (int trial = 0; trial < 6; ++trial) {
    FaceWarp warp;
    const int h = rng.uniform(100, 300), w = rng.uniform(100, 300), y = rng.uniform(0, 100), x = rng.uniform(0, 100);
    warp.region = cv::Rect(x, y, w, h);
    std::vector<std::pair<cv::Point2f, cv::Point2f>> bumps(2);  // centre, amplitude
    for (auto& [centre, amplitude] : bumps) {
      centre = cv::Point2f(warp.region.x + rng.uniform(0.f, 1.f) * warp.region.width,
                           warp.region.y + rng.uniform(0.f, 1.f) * warp.region.height);
      const float ay = rng.uniform(-6.f, 6.f), ax = rng.uniform(-6.f, 6.f);
      amplitude = cv::Point2f(ax, ay);
    }
    const float width = 0.25f * std::max(warp.region.width, warp.region.height);
    const int count = rng.uniform(10, 100);
    while (static_cast<int>(warp.target.size()) < count) {
      const cv::Point2f t(warp.region.x + rng.uniform(5.f, warp.region.width - 5.f),
                          warp.region.y + rng.uniform(5.f, warp.region.height - 5.f));
      const bool apart = std::none_of(warp.target.begin(), warp.target.end(), [&](const cv::Point2f& q) {
        return cv::norm(q - t) < 2.0;  // closer ones would be merged
      });
      if (!apart) continue;
      cv::Point2f moved = t;
      for (const auto& [centre, amplitude] : bumps)
        moved += amplitude * std::exp(-(cv::norm(t - centre) * cv::norm(t - centre)) / (width * width));
      warp.target.push_back(t);
      warp.source.push_back(moved);
    }
    for (double regularization : {0.0, 30.0})
      EXPECT_LT(spline_difference(warp, cv::Size(500, 500), regularization), 0.01)
          << "trial " << trial << ", regularization " << regularization;
  }
  const Landmarks detected = astronaut_landmarks();
  for (int trial = 0; trial < 6; ++trial) {
    Landmarks jittered = detected;
    for (cv::Point2f& p : jittered) {
      const float dy = rng.uniform(-3.f, 3.f), dx = rng.uniform(-3.f, 3.f);
      p += cv::Point2f(dx, dy);
    }
    const FaceWarp warp = landmark_warp(jittered, synthetic_smile(jittered, 2.0), image.size());
    for (double regularization : {0.0, 30.0})
      EXPECT_LT(spline_difference(warp, image.size(), regularization), 0.01)
          << "jittered face " << trial << ", regularization " << regularization;
  }
}
