#include <gtest/gtest.h>

#include <opencv2/imgproc.hpp>

#include "emotune/core/errors.h"
#include "emotune/face/ibug68.h"
#include "emotune/face/mouth_texture.h"
#include "face_edit_support.h"

namespace emotune {
namespace {

// The sample photo's landmarks on flat skin, with a 3 px dark line where the right smile
// fold runs (from nose wing 31 past corner 48, 7 px outside it, and down), the same line on the
// forehead, a broad soft shadow on the left cheek and dark lips.
struct FoldScene {
  Landmarks face = test::astronaut_landmarks();
  cv::Mat image;
  cv::Point fold_middle, forehead_middle, shadow_centre, lips_middle;

  FoldScene() {
    image.create(300, 420, CV_8UC3);
    image.setTo(cv::Scalar(150, 170, 200));
    const cv::Point2f wing = face[31], corner = face[ibug68::kRightMouthCorner];
    const cv::Point2f beside = corner + cv::Point2f(-7.f, 0.f), end = corner + cv::Point2f(-9.f, 14.f);
    const cv::Point2f up(0.f, -70.f);
    for (const cv::Point2f shift : {cv::Point2f(0.f, 0.f), up}) {
      cv::line(image, wing + shift, beside + shift, cv::Scalar(90, 110, 140), 3);
      cv::line(image, beside + shift, end + shift, cv::Scalar(90, 110, 140), 3);
    }
    fold_middle = 0.5f * (beside + end);
    forehead_middle = fold_middle + cv::Point(0, -70);
    std::vector<cv::Point> lips;
    for (int i = ibug68::kOuterLips.first; i <= ibug68::kOuterLips.last; ++i) lips.emplace_back(face[static_cast<std::size_t>(i)]);
    cv::fillPoly(image, std::vector<std::vector<cv::Point>>{lips}, cv::Scalar(80, 60, 150));
    lips_middle = 0.5f * (face[ibug68::kUpperLipMiddle] + face[ibug68::kLowerLipMiddle]);
    // A shadow 10 px wide (sigma) across the left fold's path: shading, not a line.
    shadow_centre = 0.5f * (face[35] + face[ibug68::kLeftMouthCorner]) + cv::Point2f(6.f, 0.f);
    cv::Mat shadow = cv::Mat::zeros(image.size(), CV_32F);
    shadow.at<float>(shadow_centre) = 1.f;
    cv::GaussianBlur(shadow, shadow, cv::Size(), 10.0);
    double peak;
    cv::minMaxLoc(shadow, nullptr, &peak);
    cv::Mat shaded;
    image.convertTo(shaded, CV_32FC3);
    for (int y = 0; y < image.rows; ++y)
      for (int x = 0; x < image.cols; ++x) shaded.at<cv::Vec3f>(y, x) *= 1.f - 0.3f * shadow.at<float>(y, x) / static_cast<float>(peak);
    shaded.convertTo(image, CV_8UC3);
  }
  cv::Rect everywhere() const { return cv::Rect(cv::Point(), image.size()); }
};

double grey_at(const cv::Mat& bgr, cv::Point p) {
  const cv::Vec3b v = bgr.at<cv::Vec3b>(p);
  return 0.114 * v[0] + 0.587 * v[1] + 0.299 * v[2];
}

TEST(SmileFolds, ThinDarkLinesInTheFoldBandAreLifted) {
  const FoldScene scene;
  cv::Mat relaxed = scene.image.clone();
  relax_smile_folds(relaxed, scene.face, 0.8, scene.everywhere());
  const double skin = grey_at(scene.image, scene.fold_middle + cv::Point(-12, 0));
  const double depth_before = skin - grey_at(scene.image, scene.fold_middle);
  const double depth_after = skin - grey_at(relaxed, scene.fold_middle);
  ASSERT_GT(depth_before, 50);
  EXPECT_LT(depth_after, 0.4 * depth_before) << "before " << depth_before << ", after " << depth_after;
  EXPECT_GE(depth_after, 0.0) << "lifted beyond the skin around it";
  // Each channel lifted alike: the line keeps its hue.
  const cv::Vec3b b = scene.image.at<cv::Vec3b>(scene.fold_middle), a = relaxed.at<cv::Vec3b>(scene.fold_middle);
  EXPECT_NEAR(a[0] - b[0], a[2] - b[2], 2);
}

TEST(SmileFolds, LinesElsewhereLipsAndBroadShadingStay) {
  const FoldScene scene;
  cv::Mat relaxed = scene.image.clone();
  relax_smile_folds(relaxed, scene.face, 1.0, scene.everywhere());
  EXPECT_EQ(relaxed.at<cv::Vec3b>(scene.forehead_middle), scene.image.at<cv::Vec3b>(scene.forehead_middle));
  EXPECT_EQ(relaxed.at<cv::Vec3b>(scene.lips_middle), scene.image.at<cv::Vec3b>(scene.lips_middle));
  EXPECT_LT(std::abs(grey_at(relaxed, scene.shadow_centre) - grey_at(scene.image, scene.shadow_centre)), 3.0);
  // Nothing brighter than it was, nothing outside the face's lower half.
  cv::Mat darker;
  cv::compare(relaxed, scene.image, darker, cv::CMP_LT);
  EXPECT_EQ(cv::countNonZero(darker.reshape(1)), 0);
  const int below_eyes = cvRound(scene.face[36].y);
  EXPECT_EQ(cv::norm(relaxed.rowRange(0, below_eyes), scene.image.rowRange(0, below_eyes), cv::NORM_INF), 0);
}

TEST(SmileFolds, NoAmountOrOutsideTheRegionChangesNothing) {
  const FoldScene scene;
  for (double amount : {0.0, -0.5}) {
    cv::Mat same = scene.image.clone();
    relax_smile_folds(same, scene.face, amount, scene.everywhere());
    EXPECT_EQ(cv::norm(same, scene.image, cv::NORM_INF), 0) << amount;
  }
  cv::Mat outside = scene.image.clone();
  relax_smile_folds(outside, scene.face, 1.0, cv::Rect(0, 0, 40, 40));
  EXPECT_EQ(cv::norm(outside, scene.image, cv::NORM_INF), 0);
}

TEST(SmileFolds, GreySixteenBitAndFloatPhotosAreLiftedAlike) {
  const FoldScene scene;
  cv::Mat grey8;
  cv::cvtColor(scene.image, grey8, cv::COLOR_BGR2GRAY);
  cv::Mat reference = grey8.clone();
  relax_smile_folds(reference, scene.face, 0.8, scene.everywhere());
  cv::Mat grey16, grey32;
  grey8.convertTo(grey16, CV_16U, 257.0);
  grey8.convertTo(grey32, CV_32F, 1.0 / 255);
  relax_smile_folds(grey16, scene.face, 0.8, scene.everywhere());
  relax_smile_folds(grey32, scene.face, 0.8, scene.everywhere());
  cv::Mat from16, from32;
  grey16.convertTo(from16, CV_8U, 1.0 / 257);
  grey32.convertTo(from32, CV_8U, 255.0);
  EXPECT_LE(cv::norm(from16, reference, cv::NORM_INF), 1);
  EXPECT_LE(cv::norm(from32, reference, cv::NORM_INF), 1);
  EXPECT_GT(cv::norm(reference, grey8, cv::NORM_INF), 20);
}

TEST(SmileFolds, DegenerateLandmarksAreRefused) {
  FoldScene scene;
  Landmarks same_eyes = scene.face;
  for (int i = ibug68::kLeftEye.first; i <= ibug68::kLeftEye.last; ++i)
    same_eyes[static_cast<std::size_t>(i)] = same_eyes[static_cast<std::size_t>(i - 6)];
  EXPECT_THROW(relax_smile_folds(scene.image, same_eyes, 1.0, scene.everywhere()), InvalidArgument);
}

}  // namespace
}  // namespace emotune
