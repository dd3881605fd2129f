// FaceEditor: detect/score once, render any change; D = 0 exact; per-face changes; safe
// concurrent renders; the edit moves the score the requested way (synthetic model).
#include <gtest/gtest.h>

#include <future>

#include <opencv2/imgproc.hpp>

#include "emotune/face/face_editor.h"
#include "face_edit_support.h"

using namespace emotune;
using emotune::test::astronaut_image;
using emotune::test::astronaut_landmarks;
using emotune::test::synthetic_smile;

namespace {

Photo astronaut_photo() {
  Photo photo;
  photo.pixels = astronaut_image();
  return photo;
}

DetectedFace astronaut_face(cv::Point2f shift = {0, 0}) {
  DetectedFace face;
  face.box = cv::Rect(179, 83, 88, 88) + cv::Point(cvRound(shift.x), cvRound(shift.y));
  face.landmarks = astronaut_landmarks();
  for (auto& p : face.landmarks) p += shift;
  return face;
}

std::shared_ptr<const FaceModel> smile_model() {
  static const auto model = std::make_shared<const FaceModel>(emotune::test::synthetic_smile_model());
  return model;
}

}  // namespace

TEST(FaceEditor, ZeroChangeIsExactAndChangesStayInTheFace) {
  const FaceEditor editor(astronaut_photo(), smile_model(), {astronaut_face()});
  ASSERT_EQ(editor.face_count(), 1);
  const cv::Mat& input = editor.photo().pixels;
  EXPECT_EQ(cv::norm(editor.render(0.0), input, cv::NORM_INF), 0);
  const cv::Mat happier = editor.render(1.0);
  EXPECT_GT(cv::norm(happier, input, cv::NORM_INF), 0);
  const cv::Rect region = landmark_warp(astronaut_landmarks(), astronaut_landmarks(), input.size()).region;
  cv::Mat outside_in = input.clone(), outside_out = happier.clone();
  outside_in(region).setTo(0);
  outside_out(region).setTo(0);
  EXPECT_EQ(cv::norm(outside_in, outside_out, cv::NORM_INF), 0);
}

TEST(FaceEditor, TheEditMovesTheScoreTheRequestedWay) {
  const FaceEditor editor(astronaut_photo(), smile_model(), {astronaut_face()});
  const double before = editor.faces()[0].score.strength;
  double previous = -1e9;
  for (double d : {-2.0, -1.0, 0.0, 1.0, 2.0}) {
    const double after = smile_model()->score(editor.moved_landmarks(0, d)).strength;
    EXPECT_GT(after, previous) << "D = " << d;
    if (d != 0) {
      EXPECT_GT((after - before) * d, 0) << "D = " << d;
    }
    previous = after;
  }
  // Only inner points move; the jaw stays.
  const Landmarks moved = editor.moved_landmarks(0, 1.5);
  for (int i = 0; i <= 16; ++i) EXPECT_EQ(moved[i], astronaut_landmarks()[i]);
}

TEST(FaceEditor, LargeChangesAreBoundedAsAWhole) {
  FaceEditor editor(astronaut_photo(), smile_model(), {astronaut_face()});
  editor.set_max_shift(0.02);
  const Landmarks& detected = editor.faces()[0].detected.landmarks;
  const double eyes = face_frame(detected).scale;
  const Landmarks moved = editor.moved_landmarks(0, 2.0);
  double largest = 0;
  for (int i = 0; i < kLandmarkCount; ++i) largest = std::max(largest, cv::norm(moved[i] - detected[i]));
  EXPECT_NEAR(largest / eyes, 0.02, 1e-4);
  // Bounded, the change keeps its direction: the face still scores happier.
  EXPECT_GT(smile_model()->score(moved).strength, editor.faces()[0].score.strength);
}

TEST(FaceEditor, EachFaceCanHaveItsOwnChange) {
  Photo two = astronaut_photo();
  cv::hconcat(two.pixels, two.pixels, two.pixels);
  const FaceEditor editor(two, smile_model(), {astronaut_face(), astronaut_face({512, 0})});
  ASSERT_EQ(editor.face_count(), 2);
  const cv::Mat out = editor.render(std::vector<double>{1.0, 0.0});
  const cv::Rect left(0, 0, 512, 512), right(512, 0, 512, 512);
  EXPECT_GT(cv::norm(out(left), two.pixels(left), cv::NORM_INF), 0);
  EXPECT_EQ(cv::norm(out(right), two.pixels(right), cv::NORM_INF), 0);
  // The same change for both faces gives both halves the same edit (up to the rounding
  // of float coordinates 512 pixels apart).
  const cv::Mat both = editor.render(1.0);
  EXPECT_LE(cv::norm(both(left), both(right), cv::NORM_INF), 3);
  EXPECT_LT(cv::norm(both(left), both(right), cv::NORM_L1) / (512.0 * 512 * 3), 0.01);
  EXPECT_THROW(editor.render(std::vector<double>{1.0}), std::invalid_argument);
}

TEST(FaceEditor, ConcurrentRendersAgree) {
  const FaceEditor editor(astronaut_photo(), smile_model(), {astronaut_face()});
  const cv::Mat expected = editor.render(1.25);
  std::vector<std::future<cv::Mat>> renders;
  for (int t = 0; t < 4; ++t) renders.push_back(std::async(std::launch::async, [&] { return editor.render(1.25); }));
  for (auto& r : renders) EXPECT_EQ(cv::norm(r.get(), expected, cv::NORM_INF), 0);
}

TEST(FaceEditor, RenderIntoAReusedBufferEqualsRender) {
  Photo two = astronaut_photo();
  cv::hconcat(two.pixels, two.pixels, two.pixels);
  const FaceEditor editor(two, smile_model(), {astronaut_face(), astronaut_face({512, 0})});
  cv::Mat buffer;
  for (const std::vector<double>& deltas : {std::vector<double>{1.5, -1.0}, {0.0, 2.0}, {-0.5, 0.0}, {0.0, 0.0}}) {
    editor.render_into(deltas, buffer);
    EXPECT_EQ(cv::norm(buffer, editor.render(deltas), cv::NORM_INF), 0) << deltas[0] << ", " << deltas[1];
  }
  EXPECT_EQ(cv::norm(buffer, two.pixels, cv::NORM_INF), 0);
}

TEST(FaceEditor, WithoutAModelOnlyExplicitLandmarksRender) {
  const FaceEditor editor(astronaut_photo(), nullptr, {astronaut_face()});
  EXPECT_FALSE(editor.has_model());
  EXPECT_THROW(editor.render(1.0), std::logic_error);
  const Landmarks smile = synthetic_smile(astronaut_landmarks(), 1.0);
  EXPECT_GT(cv::norm(editor.render_landmarks({smile}), editor.photo().pixels, cv::NORM_INF), 0);
}

TEST(FaceEditor, DetectsTheSamplePhotoFace) {
  EMOTUNE_REQUIRE_LANDMARK_MODEL();
  LandmarkDetector detector;
  const FaceEditor editor(astronaut_photo(), smile_model(), detector);
  ASSERT_EQ(editor.face_count(), 1);
  const Landmarks expected = astronaut_landmarks();
  for (int i = 0; i < kLandmarkCount; ++i)
    EXPECT_LT(cv::norm(editor.faces()[0].detected.landmarks[i] - expected[i]), 2.0) << "landmark " << i;
}

TEST(FaceEditor, SixteenBitPhotosAreDetectedAndStaySixteenBit) {
  EMOTUNE_REQUIRE_LANDMARK_MODEL();
  Photo photo = astronaut_photo();
  photo.pixels.convertTo(photo.pixels, CV_16U, 257.0);
  LandmarkDetector detector;
  const FaceEditor editor(photo, smile_model(), detector);
  ASSERT_EQ(editor.face_count(), 1);
  EXPECT_EQ(editor.render(1.0).type(), CV_16UC3);
}
