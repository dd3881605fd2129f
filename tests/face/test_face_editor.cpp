// FaceEditor: detect/score once, render any change; D = 0 exact; per-face changes; safe
// concurrent renders; the edit moves the score the requested way (synthetic model).
#include <gtest/gtest.h>

#include <future>

#include <opencv2/imgproc.hpp>

#include "emotune/face/face_editor.h"
#include "emotune/face/flow_warp.h"
#include "emotune/face/landmark_plausibility.h"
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
  // of float coordinates 512 pixels apart: a grey level or four at the sharper edges of
  // the less smoothed spline).
  const cv::Mat both = editor.render(1.0);
  EXPECT_LE(cv::norm(both(left), both(right), cv::NORM_INF), 4);
  EXPECT_LT(cv::norm(both(left), both(right), cv::NORM_L1) / (512.0 * 512 * 3), 0.01);
  EXPECT_THROW(editor.render(std::vector<double>{1.0}), emotune::InvalidArgument);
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

TEST(FaceEditor, EyesStayOpen) {
  const Landmarks detected = astronaut_landmarks();
  Landmarks squint = detected, wide = detected;
  for (int i : {40, 41, 46, 47}) squint[i].y -= 12;  // lower lids above the upper ones: closed and crossed
  for (int i : {37, 38, 43, 44}) wide[i].y -= 6;     // upper lids far up
  keep_eyes_open(detected, squint);
  keep_eyes_open(detected, wide);
  for (const auto& lid : {std::pair{37, 41}, std::pair{38, 40}, std::pair{43, 47}, std::pair{44, 46}}) {
    const cv::Point2f across = detected[lid.second] - detected[lid.first];
    const double before = cv::norm(across);
    const cv::Point2f unit = across * static_cast<float>(1.0 / before);
    EXPECT_NEAR((squint[lid.second] - squint[lid.first]).dot(unit), 0.7 * before, 1e-3) << lid.first;
    EXPECT_NEAR((wide[lid.second] - wide[lid.first]).dot(unit), 1.3 * before, 1e-3) << lid.first;
  }
  Landmarks unchanged = detected;
  keep_eyes_open(detected, unchanged);
  EXPECT_EQ(unchanged, detected);
}

TEST(FaceEditor, InnerLipsDoNotCross) {
  const Landmarks detected = astronaut_landmarks();
  Landmarks crossed = detected;
  for (int i : {61, 62, 63}) crossed[i].y += 10;  // upper inner lip pushed below the lower one
  keep_lips_apart(detected, crossed);
  for (const auto& lip : {std::pair{61, 67}, std::pair{62, 66}, std::pair{63, 65}}) {
    const double before = detected[lip.second].y - detected[lip.first].y;  // the sample face is upright
    EXPECT_GE(crossed[lip.second].y - crossed[lip.first].y, std::min(before, 0.0) - 0.05) << lip.first;
  }
  Landmarks unchanged = detected;
  keep_lips_apart(detected, unchanged);
  EXPECT_EQ(unchanged, detected);
}

// The "o" of the models' low tail (mouth narrowed a lot, lips opened down the face) on an
// open mouth: the lips open no wider than detected, the mouth narrows by at most twice the
// corners' drop, and a mouth that would widen keeps its width.
TEST(FaceEditor, LessHappyMouthDoesNotRoundIntoAnO) {
  Landmarks detected = astronaut_landmarks();  // upright: down the face is +y
  for (int i : {65, 66, 67, 56, 57, 58}) detected[i].y += 4;  // an open mouth
  const auto opening = [](const Landmarks& p, int upper, int lower) { return p[lower].y - p[upper].y; };
  const auto width = [](const Landmarks& p) { return p[54].x - p[48].x; };
  const auto drop = [](const Landmarks& p) { return 0.5 * (p[48].y + p[54].y) - 0.5 * (p[51].y + p[57].y); };
  Landmarks rounded = detected;
  rounded[48] += cv::Point2f(8, 3);  // corners in by 8 px each, down by 3 px
  rounded[54] += cv::Point2f(-8, 3);
  for (int i : {61, 62, 63, 50, 51, 52}) rounded[i].y -= 2.5f;  // and the lips opened by 5 px
  for (int i : {65, 66, 67, 56, 57, 58}) rounded[i].y += 2.5f;
  keep_mouth_from_rounding(detected, rounded);
  for (const auto& lip : {std::pair{61, 67}, std::pair{62, 66}, std::pair{63, 65}, std::pair{50, 58},
                          std::pair{51, 57}, std::pair{52, 56}})
    EXPECT_LE(opening(rounded, lip.first, lip.second), opening(detected, lip.first, lip.second) + 0.05) << lip.first;
  const double narrower = width(detected) - width(rounded);
  EXPECT_GT(narrower, 0);  // still narrower: the corners dropped
  EXPECT_LE(narrower, 2 * (drop(rounded) - drop(detected)) + 0.1);  // the face is upright within a degree
  EXPECT_LT(narrower, 16 - 8);

  Landmarks wider = detected;
  wider[48].x -= 5, wider[54].x += 5;
  keep_mouth_from_rounding(detected, wider);
  EXPECT_NEAR(width(wider), width(detected), 0.1);

  Landmarks frown = detected;  // corners down 3 px, in by 2 px, lips closing: left alone
  frown[48] += cv::Point2f(2, 3), frown[54] += cv::Point2f(-2, 3);
  for (int i : {65, 66, 67}) frown[i].y -= 2;
  Landmarks kept = frown;
  keep_mouth_from_rounding(detected, kept);
  for (int i = 0; i < kLandmarkCount; ++i) EXPECT_NEAR(cv::norm(kept[i] - frown[i]), 0, 1e-3) << i;
}

// Where a regressor's curve turns back, its less happy displacement widens the mouth and
// lifts the corners: the width is kept, and no corner ends above the lips' middle.
TEST(FaceEditor, LessHappyMouthCornersDoNotRise) {
  const Landmarks detected = astronaut_landmarks();  // upright: down the face is +y
  Landmarks smiling = detected;
  smiling[48] += cv::Point2f(-2, -3);  // out and up by 3 px
  smiling[54] += cv::Point2f(2, -2);
  for (int i : {49, 59, 53, 55}) smiling[i].y -= 1;
  for (int i : {51, 57}) smiling[i].y += 0.5f;  // the lips' middle a little down
  keep_mouth_from_rounding(detected, smiling);
  const auto rise = [&](int i) {
    const double middle = 0.5 * ((smiling[51].y - detected[51].y) + (smiling[57].y - detected[57].y));
    return middle - (smiling[i].y - detected[i].y);
  };
  // Image rows: down the face within the astronaut's slight tilt.
  EXPECT_LE(rise(48), 0.05);
  EXPECT_LE(rise(54), 0.05);
  EXPECT_NEAR(smiling[54].x - smiling[48].x, detected[54].x - detected[48].x, 0.1);
  // The lip points beside the corners follow, so the lip line does not kink.
  for (int i : {49, 59, 53, 55}) EXPECT_GT(smiling[i].y - detected[i].y, -1.0 + 0.2) << i;
}

// The editor applies it to every less happy edit: a D = -2 edit of the open mouth does not
// open it wider.
// A model whose least happy faces talk (its frown drops the lower lip) must not open the
// mouth when an edit makes the face less happy.
TEST(FaceEditor, LessHappyEditDoesNotOpenTheMouth) {
  DetectedFace open_mouth = astronaut_face();
  for (int i : {65, 66, 67, 56, 57, 58}) open_mouth.landmarks[i].y += 4;
  static const auto talking_frowns = std::make_shared<const FaceModel>(emotune::test::synthetic_smile_model(true));
  const FaceEditor editor(astronaut_photo(), talking_frowns, {open_mouth});
  // The model itself asks for an opening mouth.
  const Landmarks asked = talking_frowns->moved_landmarks(open_mouth.landmarks, editor.faces()[0].score, -2.0);
  EXPECT_GT(asked[66].y - asked[62].y, open_mouth.landmarks[66].y - open_mouth.landmarks[62].y + 1.0);
  for (double d : {-1.0, -2.0, -3.0}) {
    const Landmarks moved = editor.moved_landmarks(0, d);
    for (const auto& lip : {std::pair{61, 67}, std::pair{62, 66}, std::pair{63, 65}, std::pair{51, 57}})
      // Image rows here; the constraint holds down the face, which the astronaut's slight
      // tilt turns by hundredths of a pixel.
      EXPECT_LE(moved[lip.second].y - moved[lip.first].y,
                open_mouth.landmarks[lip.second].y - open_mouth.landmarks[lip.first].y + 0.05)
          << "D = " << d << ", lip " << lip.first;
  }
}

// A closed mouth made happier gets wider with its corners up, but stays closed (a warp would
// stretch the closed lips into a flat patch where the model wants teeth); an open one
// opens further as the model asks.
TEST(FaceEditor, HappierEditKeepsAClosedMouthClosed) {
  DetectedFace closed = astronaut_face();
  for (int k = 0; k < 3; ++k) closed.landmarks[65 + k].y = closed.landmarks[63 - k].y;  // inner lips together
  const FaceEditor editor(astronaut_photo(), smile_model(), {closed});
  const Landmarks& detected = editor.faces()[0].detected.landmarks;
  const double eye_distance = face_frame(detected).scale;
  const auto opening = [](const Landmarks& p) { return p[66].y - p[62].y; };  // upright: image rows
  const Landmarks asked = smile_model()->moved_landmarks(detected, editor.faces()[0].score, 2.0);
  ASSERT_GT(opening(asked) - opening(detected), 0.04 * eye_distance);  // the model parts the lips
  const Landmarks moved = editor.moved_landmarks(0, 2.0);
  // (Down the face; image rows differ by the astronaut's slight tilt.)
  EXPECT_LE(opening(moved) - opening(detected), 0.02 * eye_distance + 0.15);
  EXPECT_LT(moved[48].y, detected[48].y - 0.5);  // still a smile: corners up
  EXPECT_LT(moved[54].y, detected[54].y - 0.5);
  // The lips keep their thickness: each outer point moved as its inner one.
  EXPECT_NEAR(moved[57].y - moved[66].y, detected[57].y - detected[66].y, 0.6);

  DetectedFace open = astronaut_face();
  for (int i : {65, 66, 67, 56, 57, 58}) open.landmarks[i].y += 0.25f * static_cast<float>(eye_distance);
  const FaceEditor open_editor(astronaut_photo(), smile_model(), {open});
  const Landmarks& open_detected = open_editor.faces()[0].detected.landmarks;
  const Landmarks open_asked = smile_model()->moved_landmarks(open_detected, open_editor.faces()[0].score, 2.0);
  const Landmarks open_moved = open_editor.moved_landmarks(0, 2.0);
  // The shift bound scales the whole change alike: the corner shows by how much.
  const double bound = (open_moved[48].y - open_detected[48].y) / (open_asked[48].y - open_detected[48].y);
  EXPECT_GT(opening(open_asked) - opening(open_detected), 0.04 * eye_distance);
  EXPECT_NEAR(opening(open_moved) - opening(open_detected), bound * (opening(open_asked) - opening(open_detected)), 0.1);
}

// Less happy changes have their own largest gain (the mouth kept from rounding leaves them
// less displacement): each side is calibrated within its own bound.
TEST(FaceEditor, LessHappyChangesHaveTheirOwnLargestGain) {
  EMOTUNE_REQUIRE_LANDMARK_MODEL();
  FaceEditor editor(astronaut_photo(), smile_model(), {astronaut_face()}, LandmarkDetector());
  EditCalibration calibration;
  calibration.max_gain = 1.0;
  calibration.max_gain_less_happy = 1.5;
  editor.set_calibration(calibration);
  EXPECT_LE(editor.calibrate(0, 2.0), 1.0);
  EXPECT_LE(editor.calibrate(0, -2.0), 1.5);
  // The predictor sees about half a warp's shift, so D = -2 wants more than 1.
  EXPECT_GT(editor.calibrate(0, -2.0), 1.0);
}

TEST(FaceEditor, WithoutAVerifierOrWithCalibrationOffTheGainIsOne) {
  FaceEditor open_loop(astronaut_photo(), smile_model(), {astronaut_face()});
  EXPECT_FALSE(open_loop.can_verify());
  EXPECT_EQ(open_loop.calibrate(0, 1.0), 1.0);
  EXPECT_THROW(open_loop.verified_change(0, astronaut_landmarks()), std::logic_error);
  EMOTUNE_REQUIRE_LANDMARK_MODEL();
  FaceEditor editor(astronaut_photo(), smile_model(), {astronaut_face()}, LandmarkDetector());
  EditCalibration off;
  off.enabled = false;
  editor.set_calibration(off);
  EXPECT_EQ(editor.calibrate(0, 1.0), 1.0);
  EXPECT_EQ(editor.moved_landmarks(0, 1.0), open_loop.moved_landmarks(0, 1.0));
}

// The closed loop on the sample photo with the real landmark detector: what the detector
// finds again on the edited pixels moves the score by about the request, more faithfully
// than the open loop, in order of the request; the gains between nodes are interpolated.
class ClosedLoop : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    if (test::landmark_model().empty()) return;
    detector_ = new LandmarkDetector();
    editor_ = new FaceEditor(astronaut_photo(), smile_model(), *detector_);
  }
  static void TearDownTestSuite() {
    delete editor_;
    delete detector_;
  }
  void SetUp() override { EMOTUNE_REQUIRE_LANDMARK_MODEL(); }
  static LandmarkDetector* detector_;
  static FaceEditor* editor_;
};
LandmarkDetector* ClosedLoop::detector_ = nullptr;
FaceEditor* ClosedLoop::editor_ = nullptr;

TEST_F(ClosedLoop, TheDetectorSeesTheRequestedChange) {
  ASSERT_EQ(editor_->face_count(), 1);
  EXPECT_TRUE(editor_->can_verify());
  // An unwarped face re-fits to itself.
  EXPECT_NEAR(editor_->verified_change(0, editor_->faces()[0].detected.landmarks), 0.0, 1e-3);
  FaceEditor open_loop(astronaut_photo(), smile_model(), {editor_->faces()[0].detected}, *detector_);
  EditCalibration off;
  off.enabled = false;
  open_loop.set_calibration(off);
  for (double d : {-2.0, -1.0, 1.0, 2.0}) {
    const double closed = editor_->verified_change(0, editor_->moved_landmarks(0, d));
    const double open = open_loop.verified_change(0, open_loop.moved_landmarks(0, d));
    EXPECT_NEAR(closed / d, 1.0, 0.35) << "D = " << d << " (open loop: " << open / d << ")";
    // No worse than the open loop, unless both are within the calibration's tolerance.
    EXPECT_LE(std::abs(closed - d), std::max(std::abs(open - d), editor_->calibration().tolerance * std::abs(d)) + 1e-9)
        << "D = " << d;
  }
  // And the full detector (HOG box and shape predictor) run again on the rendered photo.
  for (double d : {-1.0, 1.0}) {
    const cv::Mat edited = detection_image(editor_->render(d));
    const auto found = LandmarkDetector(*detector_).detect(edited);
    ASSERT_EQ(found.size(), 1u);
    const double achieved = smile_model()->score(edited, found[0].landmarks).strength - editor_->faces()[0].score.strength;
    EXPECT_NEAR(achieved / d, 1.0, 0.3) << "D = " << d;
  }
}

// The redetecting check is what eval-edit measures: the full detector on the rendered photo.
TEST_F(ClosedLoop, RedetectionIsTheFullDetectorOnTheEditedPhoto) {
  LandmarkDetector full(*detector_);
  const FaceScore& before = editor_->faces()[0].score;
  for (double d : {-2.0, 2.0}) {
    const double texture = editor_->texture_weight() * d * std::min(1.0, editor_->calibrate(0, d));
    const double checked = editor_->verified_change(0, editor_->moved_landmarks(0, d), texture, true);
    const cv::Mat edited = detection_image(editor_->render(d));
    const std::vector<DetectedFace> found = full.detect(edited);
    const DetectedFace* again = overlapping_face(found, editor_->faces()[0].detected.box);
    ASSERT_NE(again, nullptr) << "D = " << d;
    EXPECT_NEAR(checked, smile_model()->score(edited, again->landmarks).strength - before.strength, 1e-4) << "D = " << d;
  }
}

// Over the range; beyond |D| = 2 the shift bound saturates and the re-fit may fall back.
TEST_F(ClosedLoop, MonotoneInTheRequest) {
  double previous = -1e9;
  for (double d : {-2.0, -1.5, -1.0, -0.5, 0.0, 0.5, 1.0, 1.5, 2.0}) {
    const double achieved = d == 0 ? 0.0 : editor_->verified_change(0, editor_->moved_landmarks(0, d));
    EXPECT_GT(achieved, previous) << "D = " << d;
    previous = achieved;
  }
}

TEST_F(ClosedLoop, GainsBetweenNodesAreInterpolated) {
  const double g1 = editor_->calibrate(0, 1.0), g2 = editor_->calibrate(0, 1.5);  // neighbouring nodes
  EXPECT_NEAR(editor_->calibrate(0, 1.125), 0.75 * g1 + 0.25 * g2, 1e-12);
  EXPECT_EQ(editor_->calibrate(0, 7.0), editor_->calibrate(0, 3.0));  // beyond the outer node: its gain
  EXPECT_EQ(editor_->calibrate(0, 0.1), editor_->calibrate(0, 0.5));  // inside the inner node: its gain
  EXPECT_EQ(editor_->calibrate(0, 0.0), 1.0);
}

TEST_F(ClosedLoop, GainsDoNotDependOnTheOrderOfTheNodesVisited) {
  // A slider that reaches +2 first and one that reaches +1 first give the same edits.
  FaceEditor outer_first(astronaut_photo(), smile_model(), {editor_->faces()[0].detected}, *detector_);
  FaceEditor inner_first(astronaut_photo(), smile_model(), {editor_->faces()[0].detected}, *detector_);
  const double outer = outer_first.calibrate(0, 2.0), inner = outer_first.calibrate(0, 1.0);
  EXPECT_EQ(inner_first.calibrate(0, 1.0), inner);
  EXPECT_EQ(inner_first.calibrate(0, 2.0), outer);
  for (double d : {-2.0, -1.0, -0.5}) EXPECT_EQ(outer_first.calibrate(0, d), inner_first.calibrate(0, d)) << d;
}

TEST_F(ClosedLoop, ZeroIsExactAndOnlyTheFaceChanges) {
  const cv::Mat& input = editor_->photo().pixels;
  EXPECT_EQ(cv::norm(editor_->render(0.0), input, cv::NORM_INF), 0);
  const cv::Rect region =
      landmark_warp(editor_->faces()[0].detected.landmarks, editor_->faces()[0].detected.landmarks, input.size()).region;
  for (double d : {-2.0, 2.0}) {
    cv::Mat outside_in = input.clone(), outside_out = editor_->render(d);
    EXPECT_GT(cv::norm(outside_out, input, cv::NORM_INF), 0);
    outside_in(region).setTo(0);
    outside_out(region).setTo(0);
    EXPECT_EQ(cv::norm(outside_in, outside_out, cv::NORM_INF), 0) << "D = " << d;
  }
}

TEST_F(ClosedLoop, NeverFoldsUpToThree) {
  const Landmarks& detected = editor_->faces()[0].detected.landmarks;
  const cv::Size size = editor_->photo().pixels.size();
  for (double d = -3.0; d <= 3.0; d += 0.5) {
    const FaceWarp warp = landmark_warp(detected, editor_->moved_landmarks(0, d), size);
    const cv::Mat coarse = coarse_backward_flow(warp, size, editor_->warp_settings(), editor_->photo().pixels);
    EXPECT_GT(min_flow_jacobian(dense_flow(coarse, warp.region.size())), 0.0) << "D = " << d;
  }
}

TEST_F(ClosedLoop, ConcurrentFirstRendersAgree) {
  // Fresh gains, calibrated by whichever thread asks first.
  const FaceEditor editor(astronaut_photo(), smile_model(), {editor_->faces()[0].detected}, *detector_);
  std::vector<std::future<cv::Mat>> renders;
  for (int t = 0; t < 3; ++t) renders.push_back(std::async(std::launch::async, [&] { return editor.render(1.5); }));
  const cv::Mat expected = editor_->render(1.5);
  for (auto& r : renders) EXPECT_EQ(cv::norm(r.get(), expected, cv::NORM_INF), 0);
}

// What an edit reaches, for the studio's label and the command line's happiness_reached:
// the full detector run again on the rendered photo sees the same strength (the nearby
// scan finds the box the full one finds on this photo), delta = 0 is the score itself.
TEST_F(ClosedLoop, ReachedStrengthIsTheEditedPhotoRescored) {
  LandmarkDetector full(*detector_);
  const double before = editor_->faces()[0].score.strength;
  EXPECT_EQ(editor_->reached_strength(0, 0.0), before);
  for (double d : {-1.5, -0.75, 1.0, 2.0}) {
    const std::optional<double> reached = editor_->reached_strength(0, d);
    ASSERT_TRUE(reached.has_value()) << "D = " << d;
    const cv::Mat edited = detection_image(editor_->render(d));
    const std::vector<DetectedFace> found = full.detect(edited);
    const DetectedFace* again = overlapping_face(found, editor_->faces()[0].detected.box);
    ASSERT_NE(again, nullptr) << "D = " << d;
    EXPECT_NEAR(*reached, smile_model()->score(edited, again->landmarks).strength, 1e-4) << "D = " << d;
    EXPECT_GT((*reached - before) * d, 0.0) << "D = " << d;
    EXPECT_EQ(editor_->reached_strength(0, d), reached) << "D = " << d;  // cached, the same
  }
  EXPECT_THROW(editor_->reached_strength(1, 1.0), std::out_of_range);
}

TEST(FaceEditor, WithoutAVerifierNothingIsReported) {
  const FaceEditor editor(astronaut_photo(), smile_model(), {astronaut_face()});
  EXPECT_FALSE(editor.reached_strength(0, 1.0).has_value());
  EXPECT_FALSE(editor.reached_strength(0, 0.0).has_value());
}
