#include <gtest/gtest.h>

#include <random>

#include <opencv2/imgproc.hpp>

#include "emotune/face/mouth_appearance.h"
#include "face_model_support.h"

namespace emotune {
namespace {

Landmarks face_at(std::uint64_t seed) {
  std::mt19937_64 rng(seed);
  return test::synthetic_face(0.0, 0.0, rng, 0.0);
}

double mean_difference(const cv::Mat& a, const cv::Mat& b) {
  cv::Mat d;
  cv::absdiff(a, b, d);
  return cv::mean(d)[0];
}

// Landmarks and picture moved by the same similarity transform.
Landmarks transformed(const Landmarks& lm, const cv::Mat& m) {
  Landmarks out = lm;
  std::vector<cv::Point2f> points(lm.begin(), lm.end()), moved;
  cv::transform(points, moved, m);
  std::copy(moved.begin(), moved.end(), out.begin());
  return out;
}

TEST(MouthPatch, IsTheAlignedMouthWhateverTheRotationScaleAndChannels) {
  const Landmarks face = face_at(1);
  const cv::Mat image = test::synthetic_face_image(face, 0.8);
  const cv::Mat patch = mouth_patch(image, face);
  ASSERT_EQ(patch.type(), CV_8UC1);
  ASSERT_EQ(patch.size(), cv::Size(kMouthPatchWidth, kMouthPatchHeight));
  // the teeth (bright) sit in the middle of the crop; without them the mouth is dark there
  EXPECT_GT(patch.at<std::uint8_t>(16, 24), 150);
  EXPECT_LT(mouth_patch(test::synthetic_face_image(face, 0.0), face).at<std::uint8_t>(16, 24), 100);

  cv::Mat colour, alpha;
  cv::cvtColor(image, colour, cv::COLOR_GRAY2BGR);
  cv::cvtColor(image, alpha, cv::COLOR_GRAY2BGRA);
  EXPECT_LT(mean_difference(mouth_patch(colour, face), patch), 1.0);
  EXPECT_LT(mean_difference(mouth_patch(alpha, face), patch), 1.0);

  // rotated by 20 degrees and scaled 1.3x about the image centre
  const cv::Mat m = cv::getRotationMatrix2D(cv::Point2f(125, 125), 20.0, 1.3);
  cv::Mat turned;
  cv::warpAffine(image, turned, m, image.size(), cv::INTER_LINEAR, cv::BORDER_REPLICATE);
  EXPECT_LT(mean_difference(mouth_patch(turned, transformed(face, m)), patch), 6.0);
}

TEST(MouthPatch, ALargePhotoIsShrunkBeforeCropping) {
  const Landmarks face = face_at(2);
  const cv::Mat image = test::synthetic_face_image(face, 0.5);
  cv::Mat large;
  cv::resize(image, large, cv::Size(), 8.0, 8.0, cv::INTER_CUBIC);
  // a fine checkerboard on the large photo: averaged away, not aliased into the crop
  for (int y = 0; y < large.rows; ++y)
    for (int x = 0; x < large.cols; ++x) large.at<std::uint8_t>(y, x) = cv::saturate_cast<std::uint8_t>(large.at<std::uint8_t>(y, x) + ((x + y) % 2 ? 20 : -20));
  const cv::Mat m = (cv::Mat_<double>(2, 3) << 8, 0, 3.5, 0, 8, 3.5);  // pixel centres of the 8x resize
  EXPECT_LT(mean_difference(mouth_patch(large, transformed(face, m)), mouth_patch(image, face)), 4.0);
}

TEST(MouthPatch, FacesAtTheBorderAndFlatImagesGiveFiniteDescriptors) {
  const Landmarks face = face_at(3);
  Landmarks shifted = face;
  for (auto& p : shifted) p.y += 110.0f;  // the mouth partly below the image
  const cv::Mat image = test::synthetic_face_image(face, 0.3);
  EXPECT_TRUE(mouth_descriptor(mouth_patch(image, shifted)).allFinite());
  const Vector flat = mouth_descriptor(mouth_patch(cv::Mat(250, 250, CV_8UC1, cv::Scalar(0)), face));
  ASSERT_EQ(flat.size(), kMouthDescriptorDimension);
  EXPECT_TRUE(flat.allFinite());
  EXPECT_EQ(flat.cwiseAbs().maxCoeff(), 0.0);
  const Vector d = mouth_descriptor(mouth_patch(image, face));
  EXPECT_TRUE(d.allFinite());
  EXPECT_GT(d.cwiseAbs().maxCoeff(), 0.1);
}

TEST(MouthPatch, BadInputIsAnError) {
  const Landmarks face = face_at(4);
  EXPECT_THROW(mouth_patch(cv::Mat(), face), emotune::InvalidArgument);
  EXPECT_THROW(mouth_patch(cv::Mat(250, 250, CV_16UC1, cv::Scalar(0)), face), emotune::InvalidArgument);
  Landmarks nan = face;
  nan[50].x = std::numeric_limits<float>::quiet_NaN();
  EXPECT_THROW(mouth_patch(cv::Mat(250, 250, CV_8UC1), nan), emotune::InvalidArgument);
  Landmarks flat = face;
  for (int i = 48; i <= 59; ++i) flat[i].y = (face[36].y + face[45].y) / 2;  // mouth on the eye line
  EXPECT_THROW(mouth_patch(cv::Mat(250, 250, CV_8UC1), flat), emotune::InvalidArgument);
  Landmarks far = face;
  for (auto& p : far) p += cv::Point2f(5000.0f, 0.0f);
  EXPECT_THROW(mouth_patch(cv::Mat(250, 250, CV_8UC1), far), emotune::InvalidArgument);
  EXPECT_THROW(mouth_descriptor(cv::Mat(10, 10, CV_8UC1)), emotune::InvalidArgument);
}

}  // namespace
}  // namespace emotune
