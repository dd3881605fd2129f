#include <gtest/gtest.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <thread>

#include <dlib/image_processing.h>
#include <dlib/opencv/cv_image.h>
#include <opencv2/imgproc.hpp>

#include "emotune/face/landmark_detector.h"
#include "../photo_support.h"
#include "../test_support.h"

namespace emotune {
namespace {
namespace fs = std::filesystem;

cv::Mat lfw_face() { return test::read_bgr(test::fixture("face/lfw/images/Pete_Sampras/Pete_Sampras_0005.jpg")); }

TEST(LandmarkDetector, OverlappingFaceIsTheBestMatchAboveAThird) {
  std::vector<DetectedFace> faces(3);
  faces[0].box = cv::Rect(200, 0, 100, 100);  // no overlap
  faces[1].box = cv::Rect(30, 0, 100, 100);   // IoU 70 / 130
  faces[2].box = cv::Rect(10, 10, 100, 100);  // IoU 8100 / 11900
  const cv::Rect box(0, 0, 100, 100);
  EXPECT_EQ(overlapping_face(faces, box), &faces[2]);
  const std::vector<cv::Rect> boxes = {faces[0].box, faces[1].box, faces[2].box};
  EXPECT_EQ(overlapping_box(boxes, box), &boxes[2]);
  EXPECT_EQ(overlapping_box({faces[0].box}, box), nullptr);
  faces.pop_back();
  EXPECT_EQ(overlapping_face(faces, box), &faces[1]);
  faces[1].box = cv::Rect(60, 0, 100, 100);  // IoU 40 / 160: below a third
  EXPECT_EQ(overlapping_face(faces, box), nullptr);
  EXPECT_EQ(overlapping_face({}, box), nullptr);
}

TEST(LandmarkDetector, MissingModelSaysHowToGetIt) {
  LandmarkDetectorOptions o;
  o.model_path = "/nonexistent/shape_predictor.dat";
  try {
    LandmarkDetector d(o);
    FAIL();
  } catch (const LandmarkModelError& e) {
    EXPECT_NE(std::string(e.what()).find("/nonexistent/shape_predictor.dat"), std::string::npos);
    EXPECT_NE(std::string(e.what()).find("libdlib-data"), std::string::npos);
  }
}

TEST(LandmarkDetector, CorruptModelIsAClearError) {
  const fs::path bad = fs::temp_directory_path() / ("emotune_bad_model_" + std::to_string(::getpid()) + ".dat");
  std::ofstream(bad) << "not a shape predictor";
  LandmarkDetectorOptions o;
  o.model_path = bad.string();
  EXPECT_THROW(LandmarkDetector d(o), LandmarkModelError);
  fs::remove(bad);
}

TEST(LandmarkDetector, ModelPathOptionThenEnvironmentThenDebian) {
  EXPECT_EQ(resolve_landmark_model_path("/x.dat"), "/x.dat");
  const char* old = std::getenv("EMOTUNE_LANDMARKS");
  const std::string saved = old ? old : "";
  ::setenv("EMOTUNE_LANDMARKS", "/from/env.dat", 1);
  EXPECT_EQ(resolve_landmark_model_path(""), "/from/env.dat");
  ::unsetenv("EMOTUNE_LANDMARKS");
  EXPECT_EQ(resolve_landmark_model_path(""), kDefaultLandmarkModel);
  if (old) ::setenv("EMOTUNE_LANDMARKS", saved.c_str(), 1);
}

class Detector : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    if (!test::landmark_model().empty()) {
      LandmarkDetectorOptions o;
      o.model_path = test::landmark_model().string();
      detector_ = new LandmarkDetector(o);
    }
  }
  static void TearDownTestSuite() { delete detector_; }
  void SetUp() override { EMOTUNE_REQUIRE_LANDMARK_MODEL(); }
  static LandmarkDetector* detector_;
};
LandmarkDetector* Detector::detector_ = nullptr;

TEST_F(Detector, FindsTheFaceAndItsLandmarks) {
  const cv::Mat image = lfw_face();
  ASSERT_FALSE(image.empty());
  const auto faces = detector_->detect(image);
  ASSERT_EQ(faces.size(), 1u);
  const cv::Rect box = faces[0].box;
  EXPECT_GT(box.width, 60);
  const cv::Rect loose(box.x - box.width / 4, box.y - box.height / 4, box.width * 3 / 2, box.height * 3 / 2);
  for (const auto& p : faces[0].landmarks) EXPECT_TRUE(loose.contains(cv::Point(p))) << p;
  // left eye left of right eye, mouth below nose
  EXPECT_LT(faces[0].landmarks[36].x, faces[0].landmarks[45].x);
  EXPECT_GT(faces[0].landmarks[57].y, faces[0].landmarks[33].y);
}

TEST_F(Detector, GreyBgraAndLargeCopiesAgree) {
  const cv::Mat image = lfw_face();
  cv::Mat grey, bgra, large;
  cv::cvtColor(image, grey, cv::COLOR_BGR2GRAY);
  cv::cvtColor(image, bgra, cv::COLOR_BGR2BGRA);
  const auto base = detector_->detect(image);
  ASSERT_EQ(base.size(), 1u);
  for (const cv::Mat& m : {grey, bgra}) {
    const auto f = detector_->detect(m);
    ASSERT_EQ(f.size(), 1u);
    EXPECT_EQ(f[0].landmarks, base[0].landmarks);
  }
  // A 4x copy is searched at the working size; the landmarks scale with it.
  cv::resize(image, large, cv::Size(), 4.0, 4.0, cv::INTER_CUBIC);
  LandmarkDetectorOptions o = detector_->options();
  o.working_size = 400;
  const auto f = LandmarkDetector(o).detect(large);
  ASSERT_EQ(f.size(), 1u);
  EXPECT_LT(cv::norm(f[0].landmarks[30] - 4.0f * base[0].landmarks[30]), 12.0);
}

// detect_nearby finds what detect() finds, on an LFW photo and on a 12-megapixel photo
// (the sample photo enlarged 5.5 times on a 4000 x 3000 canvas: searched at the working size).
TEST_F(Detector, DetectNearbyFindsTheSameFaces) {
  cv::Mat large(3000, 4000, CV_8UC3, cv::Scalar(90, 120, 150)), sample;
  cv::resize(test::read_bgr(test::shipped("samples/astronaut.png").string()), sample,
             cv::Size(2816, 2816), 0, 0, cv::INTER_CUBIC);
  sample.copyTo(large(cv::Rect(700, 100, 2816, 2816)));
  for (const cv::Mat& image : {lfw_face(), large}) {
    const auto faces = detector_->detect(image);
    ASSERT_EQ(faces.size(), 1u) << image.size();
    const auto near = detector_->detect_nearby(image, faces[0].box);
    ASSERT_EQ(near.size(), 1u) << image.size();
    EXPECT_EQ(near[0].box, faces[0].box);
    EXPECT_EQ(near[0].landmarks, faces[0].landmarks);
    EXPECT_EQ(near[0].detection_score, faces[0].detection_score);
  }
}

TEST_F(Detector, WholeImageFaceAndFitUseTheGivenBox) {
  LandmarkDetectorOptions o = detector_->options();
  o.whole_image_face = true;
  LandmarkDetector whole(o);
  cv::Mat crop = lfw_face()(cv::Rect(60, 60, 130, 130)).clone();
  const auto faces = whole.detect(crop);
  ASSERT_EQ(faces.size(), 1u);
  EXPECT_EQ(faces[0].box, cv::Rect(0, 0, 130, 130));
  EXPECT_EQ(whole.fit(crop, cv::Rect(0, 0, 130, 130)), faces[0].landmarks);
}

TEST_F(Detector, FitOnTheFoundBoxGivesTheFoundLandmarksOnAnyCanvas) {
  const cv::Mat image = lfw_face();
  const auto faces = detector_->detect(image);
  ASSERT_EQ(faces.size(), 1u);
  const Landmarks again = detector_->fit(image, faces[0].box);
  for (int i = 0; i < kLandmarkCount; ++i) EXPECT_LT(cv::norm(again[i] - faces[0].landmarks[i]), 1e-3) << i;
  // fit reads only the face's neighbourhood: the same face on a large canvas fits alike.
  cv::Mat canvas(2000, 3000, CV_8UC3, cv::Scalar(40, 90, 160));
  const cv::Point at(1700, 900);
  image.copyTo(canvas(cv::Rect(at, image.size())));
  const Landmarks moved = detector_->fit(canvas, faces[0].box + at);
  for (int i = 0; i < kLandmarkCount; ++i)
    EXPECT_LT(cv::norm(moved[i] - (faces[0].landmarks[i] + cv::Point2f(at))), 1e-3) << "landmark " << i;
}

TEST_F(Detector, SubPixelLandmarksRoundToDlibsOwn) {
  // The detector evaluates dlib's cascade itself (faster, keeping the fractions): rounded,
  // its landmarks are dlib::shape_predictor's.
  dlib::shape_predictor reference;
  dlib::deserialize(detector_->model_path()) >> reference;
  cv::Mat grey;
  cv::cvtColor(lfw_face(), grey, cv::COLOR_BGR2GRAY);
  const auto faces = detector_->detect(grey);
  ASSERT_EQ(faces.size(), 1u);
  const cv::Rect& b = faces[0].box;
  const dlib::full_object_detection shape =
      reference(dlib::cv_image<unsigned char>(grey), dlib::rectangle(b.x, b.y, b.x + b.width - 1, b.y + b.height - 1));
  int fractional = 0;
  for (int i = 0; i < kLandmarkCount; ++i) {
    const cv::Point2f p = faces[0].landmarks[i];
    EXPECT_LE(std::abs(p.x - shape.part(i).x()), 0.5f + 1e-3f) << "landmark " << i;
    EXPECT_LE(std::abs(p.y - shape.part(i).y()), 0.5f + 1e-3f) << "landmark " << i;
    fractional += p.x != std::round(p.x);
  }
  EXPECT_GT(fractional, 30);
}

TEST_F(Detector, NoFaceAndWrongTypes) {
  EXPECT_TRUE(detector_->detect(test::read_bgr(test::fixture("face/no_face.png"))).empty());
  EXPECT_THROW(detector_->detect(cv::Mat()), emotune::InvalidArgument);
  EXPECT_THROW(detector_->detect(cv::Mat(50, 50, CV_16UC3, cv::Scalar::all(0))), emotune::InvalidArgument);
}

TEST_F(Detector, ClonesDetectTheSameAndRunInParallel) {
  const cv::Mat image = lfw_face();
  const auto base = detector_->detect(image);
  std::vector<LandmarkDetector> clones(2, *detector_);
  std::vector<std::vector<DetectedFace>> found(2);
  std::vector<std::thread> threads;
  for (int t = 0; t < 2; ++t) threads.emplace_back([&, t] { found[t] = clones[t].detect(image); });
  for (auto& t : threads) t.join();
  for (const auto& f : found) {
    ASSERT_EQ(f.size(), 1u);
    EXPECT_EQ(f[0].landmarks, base[0].landmarks);
  }
}

}  // namespace
}  // namespace emotune
