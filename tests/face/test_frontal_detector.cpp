#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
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

// Copies of `photo` changed inside `box` as an edit changes a face: its lower half warped
// (a smooth sideways and downward pull, up to 3 px) and its middle brightened.
std::vector<cv::Mat> edited_copies(const cv::Mat& photo, const cv::Rect& box) {
  cv::Mat map_x(photo.size(), CV_32F), map_y(photo.size(), CV_32F);
  for (int y = 0; y < photo.rows; ++y)
    for (int x = 0; x < photo.cols; ++x) {
      const double u = (x - (box.x + 0.5 * box.width)) / (0.5 * box.width);
      const double v = (y - (box.y + 0.75 * box.height)) / (0.3 * box.height);
      const double weight = std::exp(-(u * u + v * v));
      map_x.at<float>(y, x) = static_cast<float>(x + 3.0 * weight * u);
      map_y.at<float>(y, x) = static_cast<float>(y - 3.0 * weight);
    }
  cv::Mat warped, brighter = photo.clone();
  cv::remap(photo, warped, map_x, map_y, cv::INTER_LINEAR, cv::BORDER_REPLICATE);
  const cv::Rect middle = cv::Rect(box.x + box.width / 4, box.y + box.height / 4, box.width / 2, box.height / 2) &
                          cv::Rect(0, 0, photo.cols, photo.rows);
  brighter(middle) += cv::Scalar(25);
  return {warped, brighter};
}

// nearby() scans only around a box, with the full scan's features and scores: on the photo
// the box was found in, it finds that box with the same confidence (to the bit); on edited
// copies, every box it returns is one the full scan returns with the same confidence, or
// one the full scan suppressed with a better detection outside the scan.
TEST(FrontalDetector, NearbyFindsTheFullScansFacesToTheBit) {
  std::vector<bool> builds = {false};
  if (cpu_supports_avx2()) builds.push_back(true);
  for (const bool use_avx2 : builds) {
    FrontalDetector detector(use_avx2);
    std::size_t faces = 0, agreeing = 0, edits = 0;
    for (const cv::Mat& photo : grey_photos()) {
      for (const FrontalDetection& face : detector(photo)) {
        ++faces;
        const std::vector<FrontalDetection> near = detector.nearby(photo, face.box);
        const auto same = std::find_if(near.begin(), near.end(), [&](const FrontalDetection& d) { return d.box == face.box; });
        ASSERT_NE(same, near.end()) << "AVX2 " << use_avx2 << ", photo " << photo.size();
        EXPECT_EQ(same->confidence, face.confidence);
        for (const cv::Mat& edited : edited_copies(photo, face.box)) {
          const std::vector<FrontalDetection> full = detector(edited);
          for (const FrontalDetection& d : detector.nearby(edited, face.box)) {
            ++edits;
            const auto in_full = std::find_if(full.begin(), full.end(), [&](const FrontalDetection& f) { return f.box == d.box; });
            if (in_full != full.end()) {
              EXPECT_EQ(in_full->confidence, d.confidence);
              ++agreeing;
              continue;
            }
            EXPECT_TRUE(std::any_of(full.begin(), full.end(), [&](const FrontalDetection& f) {
              return f.confidence > d.confidence && (f.box & d.box).area() > 0;
            })) << "a box the full scan neither finds nor suppresses";
          }
        }
      }
    }
    EXPECT_GE(faces, 8u);
    EXPECT_GE(agreeing, edits * 9 / 10) << "most edited faces' boxes are the full scan's";
  }
}

TEST(FrontalDetector, NearbyOfWrongInputThrows) {
  FrontalDetector detector;
  cv::Mat colour(100, 100, CV_8UC3, cv::Scalar::all(0));
  EXPECT_THROW(detector.nearby(colour, cv::Rect(10, 10, 50, 50)), emotune::InvalidArgument);
  EXPECT_THROW(detector.nearby(cv::Mat(100, 100, CV_8UC1), cv::Rect(10, 10, 0, 50)), emotune::InvalidArgument);
  // Boxes and images too small for a level, or far outside the image: nothing found, no crash.
  EXPECT_TRUE(detector.nearby(cv::Mat(40, 40, CV_8UC1, cv::Scalar(128)), cv::Rect(0, 0, 30, 30)).empty());
  EXPECT_TRUE(detector.nearby(cv::Mat(300, 300, CV_8UC1, cv::Scalar(128)), cv::Rect(5000, -900, 80, 80)).empty());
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
  EXPECT_THROW(a(colour), emotune::InvalidArgument);
}

}  // namespace
}  // namespace emotune
