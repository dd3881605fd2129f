#include <gtest/gtest.h>

#include <filesystem>

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "emotune/face/frontal_detector.h"
#include "../test_support.h"

namespace emotune {
namespace {
namespace fs = std::filesystem;

// The fixture photos in grey, and a few sizes of one of them (other pyramid levels and
// a working image with rows that are not a multiple of the SIMD width).
std::vector<cv::Mat> grey_photos() {
  std::vector<cv::Mat> photos;
  for (const auto& person : fs::directory_iterator(test::fixture("face/lfw/images")))
    for (const auto& file : fs::directory_iterator(person.path()))
      photos.push_back(cv::imread(file.path().string(), cv::IMREAD_GRAYSCALE));
  photos.push_back(cv::imread(test::fixture("face/grey_face.jpg").string(), cv::IMREAD_GRAYSCALE));
  photos.push_back(cv::imread(test::fixture("face/no_face.png").string(), cv::IMREAD_GRAYSCALE));
  for (const double scale : {0.7, 1.9, 3.1}) {
    cv::Mat resized;
    cv::resize(photos.front(), resized, cv::Size(), scale, scale, cv::INTER_LINEAR);
    photos.push_back(resized);
  }
  for (const cv::Mat& p : photos) EXPECT_FALSE(p.empty());
  return photos;
}

TEST(FrontalDetector, Avx2BuildFindsTheSameFaces) {
  if (!cpu_supports_avx2()) GTEST_SKIP() << "SKIPPED: this CPU has no AVX2, so only the portable build runs";
  FrontalDetector portable(false), avx2(true);
  ASSERT_FALSE(portable.uses_avx2());
  ASSERT_TRUE(avx2.uses_avx2());
  std::size_t faces = 0;
  for (const cv::Mat& photo : grey_photos()) {
    const std::vector<FrontalDetection> expected = portable(photo), found = avx2(photo);
    ASSERT_EQ(found.size(), expected.size());
    for (std::size_t i = 0; i < found.size(); ++i) {
      EXPECT_EQ(found[i].box, expected[i].box);
      // dlib sums some lanes in another order with AVX: about 1e-6 at most on 3,000 LFW photos.
      EXPECT_NEAR(found[i].confidence, expected[i].confidence, 1e-5);
    }
    faces += found.size();
  }
  EXPECT_GE(faces, 8u);  // the LFW fixtures and their resized copies have faces
}

TEST(FrontalDetector, FindsTheFixtureFaceAndNothingInNoFace) {
  FrontalDetector detector;
  EXPECT_EQ(detector.uses_avx2(), cpu_supports_avx2());
  const std::vector<FrontalDetection> face =
      detector(cv::imread(test::fixture("face/lfw/images/Pete_Sampras/Pete_Sampras_0005.jpg").string(),
                          cv::IMREAD_GRAYSCALE));
  ASSERT_EQ(face.size(), 1u);
  EXPECT_TRUE((face[0].box & cv::Rect(0, 0, 250, 250)).area() > 0.8 * face[0].box.area());
  EXPECT_GT(face[0].confidence, 0.0);
  EXPECT_TRUE(detector(cv::imread(test::fixture("face/no_face.png").string(), cv::IMREAD_GRAYSCALE)).empty());
}

TEST(FrontalDetector, CopiesDetectAloneAndWrongTypesThrow) {
  FrontalDetector a;
  const cv::Mat photo = grey_photos().front();
  const std::vector<FrontalDetection> expected = a(photo);
  FrontalDetector b = a;
  const std::vector<FrontalDetection> found = b(photo);
  ASSERT_EQ(found.size(), expected.size());
  for (std::size_t i = 0; i < found.size(); ++i) EXPECT_EQ(found[i].box, expected[i].box);
  EXPECT_EQ(b.uses_avx2(), a.uses_avx2());
  cv::Mat colour;
  cv::cvtColor(photo, colour, cv::COLOR_GRAY2BGR);
  EXPECT_THROW(a(colour), std::invalid_argument);
}

}  // namespace
}  // namespace emotune
