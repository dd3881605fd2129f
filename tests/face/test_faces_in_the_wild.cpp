// Faces as people photograph them: small faces on a larger canvas and in groups, tight
// crops, JPEG copies of them (LandmarkDetector's small-face and padded passes); faces the
// editor leaves alone and says why (too small, partial, mouth covered) unless forced.
#include <gtest/gtest.h>

#include <cstdio>
#include <string>
#include <vector>

#include <opencv2/imgproc.hpp>

#include "emotune/face/detection_evaluation.h"
#include "emotune/face/edit_obstacle.h"
#include "emotune/face/face_editor.h"
#include "emotune/face/ibug68.h"
#include "face_edit_support.h"

namespace emotune {
namespace {

const char* const kFaces[] = {"Jennifer_Lopez/Jennifer_Lopez_0001.jpg", "Amelie_Mauresmo/Amelie_Mauresmo_0009.jpg",
                              "Hans_Blix/Hans_Blix_0020.jpg", "Gloria_Macapagal_Arroyo/Gloria_Macapagal_Arroyo_0038.jpg",
                              "Pete_Sampras/Pete_Sampras_0005.jpg", "Andre_Agassi/Andre_Agassi_0002.jpg"};

cv::Mat lfw_photo(int i) { return test::read_bgr(test::fixture(std::string("face/lfw/images/") + kFaces[i])); }

// A plain first pass, as the detector was before the extra passes.
LandmarkDetector first_pass_only() {
  LandmarkDetectorOptions o;
  o.small_face = 0;
  o.padded_pass = false;
  return LandmarkDetector(o);
}

// A smooth grey background with some texture, `size`.
cv::Mat canvas(cv::Size size) {
  cv::Mat c(size, CV_8UC3);
  cv::RNG rng(7);
  rng.fill(c, cv::RNG::UNIFORM, cv::Scalar::all(80), cv::Scalar::all(180));
  cv::GaussianBlur(c, c, cv::Size(0, 0), 4);
  return c;
}

struct Placed {
  cv::Mat image;
  std::vector<cv::Rect> boxes;  // where each face's box went
};

// Each LFW photo of `photos` shrunk so its face box is `width` px wide, in a row on a
// canvas with a face's width of room between them.
Placed shrunk_on_canvas(LandmarkDetector& detector, const std::vector<int>& photos, int width) {
  std::vector<cv::Mat> small;
  std::vector<cv::Rect> boxes;
  for (int i : photos) {
    const cv::Mat photo = lfw_photo(i);
    const std::vector<DetectedFace> found = detector.detect(photo);
    EXPECT_FALSE(found.empty()) << kFaces[i];
    if (found.empty()) continue;
    const double scale = static_cast<double>(width) / found[0].box.width;
    cv::Mat s;
    cv::resize(photo, s, cv::Size(), scale, scale, cv::INTER_AREA);
    small.push_back(s);
    const cv::Rect& b = found[0].box;
    boxes.push_back(cv::Rect(cvRound(b.x * scale), cvRound(b.y * scale), cvRound(b.width * scale), cvRound(b.height * scale)));
  }
  Placed placed;
  int side = 0;
  for (const cv::Mat& s : small) side = std::max(side, std::max(s.cols, s.rows));
  placed.image = canvas(cv::Size(static_cast<int>(small.size()) * (side + width) + 2 * width, 3 * side));
  for (std::size_t k = 0; k < small.size(); ++k) {
    const cv::Point at(width + static_cast<int>(k) * (side + width), side);
    small[k].copyTo(placed.image(cv::Rect(at, small[k].size())));
    placed.boxes.push_back(boxes[k] + at);
  }
  return placed;
}

int found_of(const std::vector<DetectedFace>& faces, const std::vector<cv::Rect>& boxes) {
  int n = 0;
  for (const cv::Rect& b : boxes) n += overlapping_face(faces, b) != nullptr;
  return n;
}

Photo photo_of(const cv::Mat& pixels) {
  Photo photo;
  photo.pixels = pixels;
  return photo;
}

cv::Mat as_jpeg(const cv::Mat& image, int quality) {
  PhotoWriteSettings settings;
  settings.jpeg_quality = quality;
  return decode_photo(encode_photo(photo_of(image), ".jpg", settings), "as_jpeg").pixels;
}

class FacesInTheWild : public ::testing::Test {
 protected:
  void SetUp() override { EMOTUNE_REQUIRE_LANDMARK_MODEL(); }
};

TEST_F(FacesInTheWild, SmallFacesOnACanvasAreFound) {
  LandmarkDetector detector, before = first_pass_only();
  for (int width : {40, 60}) {
    const Placed one = shrunk_on_canvas(detector, {0}, width);
    EXPECT_EQ(found_of(detector.detect(one.image), one.boxes), 1) << width << " px";
    if (width == 40) {
      EXPECT_EQ(found_of(before.detect(one.image), one.boxes), 0) << "the first pass alone sees it";
    }
  }
}

TEST_F(FacesInTheWild, AGroupOfSmallFacesIsFoundAlsoAsJpeg) {
  LandmarkDetector detector;
  const Placed group = shrunk_on_canvas(detector, {0, 1, 2, 3, 4, 5}, 45);
  EXPECT_EQ(found_of(detector.detect(group.image), group.boxes), 6);
  EXPECT_EQ(found_of(detector.detect(as_jpeg(group.image, 75)), group.boxes), 6);
  EXPECT_EQ(found_of(first_pass_only().detect(group.image), group.boxes), 0);
}

TEST_F(FacesInTheWild, TightCropsAreFound) {
  LandmarkDetector detector, before = first_pass_only();
  int found = 0, found_before = 0, crops = 0;
  for (int i = 0; i < 6; ++i) {
    const cv::Mat photo = lfw_photo(i);
    const std::vector<DetectedFace> faces = detector.detect(photo);
    ASSERT_FALSE(faces.empty()) << kFaces[i];
    const cv::Rect& b = faces[0].box;
    for (double factor : {1.0, 1.1}) {
      // A square crop of factor x the box around its centre, shrunk to an avatar's size.
      constexpr int kAvatar = 56;
      const int side = cvRound(b.width * factor);
      const cv::Point centre = (b.tl() + b.br()) / 2;
      const cv::Rect crop = cv::Rect(centre.x - side / 2, centre.y - side / 2, side, side) & cv::Rect(0, 0, photo.cols, photo.rows);
      cv::Mat avatar;
      cv::resize(photo(crop), avatar, cv::Size(kAvatar, kAvatar), 0, 0, cv::INTER_AREA);
      const double s = static_cast<double>(kAvatar) / crop.width;
      const cv::Rect expected(cvRound((b.x - crop.x) * s), cvRound((b.y - crop.y) * s), cvRound(b.width * s),
                              cvRound(b.height * s));
      ++crops;
      found += overlapping_face(detector.detect(avatar), expected) != nullptr;
      found_before += overlapping_face(before.detect(avatar), expected) != nullptr;
    }
  }
  EXPECT_GE(found, crops - 1) << "of " << crops;
  EXPECT_LT(found_before, found) << "the first pass alone finds " << found_before << " of " << crops;
}

TEST_F(FacesInTheWild, APortraitPaysForNoExtraPass) {
  // An LFW photo's face is a portrait's: the extra passes do not run, so nothing changes.
  LandmarkDetector detector, before = first_pass_only();
  for (int i = 0; i < 6; ++i) {
    const cv::Mat photo = lfw_photo(i);
    const std::vector<DetectedFace> now = detector.detect(photo), then = before.detect(photo);
    ASSERT_EQ(now.size(), then.size()) << kFaces[i];
    for (std::size_t k = 0; k < now.size(); ++k) EXPECT_EQ(now[k].box, then[k].box) << kFaces[i];
  }
}

TEST_F(FacesInTheWild, ACoveredMouthIsLeftAloneUnlessForced) {
  LandmarkDetector detector;
  const auto model = std::make_shared<const FaceModel>(test::synthetic_smile_model());
  int covered_found = 0, missed = 0;
  for (int i = 0; i < 6; ++i) {
    const cv::Mat photo = lfw_photo(i);
    const FaceEditor plain(photo_of(photo), model, detector);
    ASSERT_GE(plain.face_count(), 1) << kFaces[i];
    EXPECT_EQ(plain.faces()[0].skipped, "") << kFaces[i];
    for (bool microphone : {false, true}) {
      const cv::Mat covered = cover_mouth(photo, plain.faces()[0].detected.landmarks, microphone ? Occluder::kMicrophone : Occluder::kPatch);
      FaceEditor editor(photo_of(covered), model, detector);
      if (editor.face_count() == 0) continue;  // the detector no longer sees a face: nothing to edit either
      ++covered_found;
      const std::string what = std::string(kFaces[i]) + (microphone ? " microphone" : " patch");
      if (editor.faces()[0].skipped.find("mouth covered") == std::string::npos) {
        std::printf("not seen as covered (one such miss is tolerated): %s\n", what.c_str());
        ++missed;
        continue;
      }
      ASSERT_FALSE(editor.edits(0)) << what;
      // Left alone: the render moves no pixel, and the face reaches its own strength.
      const std::vector<double> happier(static_cast<std::size_t>(editor.face_count()), 1.0);
      EXPECT_EQ(cv::norm(editor.render(happier), covered, cv::NORM_INF), 0) << what;
      EXPECT_EQ(editor.reached_strength(0, 1.0), editor.faces()[0].score.strength) << what;
      editor.set_force(true);
      EXPECT_TRUE(editor.edits(0));
      EXPECT_GT(cv::norm(editor.render(happier), covered, cv::NORM_INF), 0) << what;
    }
  }
  EXPECT_GE(covered_found, 8);
  EXPECT_LE(missed, 1);
}

// eval-detect's hand: the face's own skin colour over the mouth corner on the image's left
// and the third of the lips beside it, nothing on the other corner; the photo is a copy.
TEST_F(FacesInTheWild, AHandOverAMouthCornerIsTheSkinsColourAndLeavesTheOtherCorner) {
  LandmarkDetector detector;
  EXPECT_STREQ(to_string(Occluder::kHand), "hand");
  for (int i = 0; i < 6; ++i) {
    const cv::Mat photo = lfw_photo(i), kept = photo.clone();
    const std::vector<DetectedFace> faces = detector.detect(photo);
    ASSERT_FALSE(faces.empty()) << kFaces[i];
    const Landmarks& l = faces[0].landmarks;
    const cv::Mat covered = cover_mouth(photo, l, Occluder::kHand);
    EXPECT_EQ(cv::norm(photo, kept, cv::NORM_INF), 0) << kFaces[i];
    cv::Mat changed;
    cv::compare(covered.reshape(1), photo.reshape(1), changed, cv::CMP_NE);
    changed = changed.reshape(3);
    cv::Mat any;
    cv::transform(changed, any, cv::Matx13f(1, 1, 1));
    const cv::Point corner = l[ibug68::kRightMouthCorner], other = l[ibug68::kLeftMouthCorner];
    EXPECT_NE(any.at<uchar>(corner), 0) << kFaces[i] << ": the corner is not covered";
    EXPECT_EQ(any.at<uchar>(other), 0) << kFaces[i] << ": the other corner is covered";
    const cv::Point tip = l[ibug68::kRightMouthCorner] + 0.34f * (l[ibug68::kLeftMouthCorner] - l[ibug68::kRightMouthCorner]);
    EXPECT_LE(cv::boundingRect(any).br().x, tip.x + 4) << kFaces[i] << ": covers beyond a third of the lips";
    // Its colour: the skin's under the eyes, in Lab a*b* within 12 (lips are redder).
    cv::Mat lab_photo, lab_covered;
    cv::cvtColor(photo, lab_photo, cv::COLOR_BGR2Lab);
    cv::cvtColor(covered, lab_covered, cv::COLOR_BGR2Lab);
    const cv::Point2f below_eyes = 0.5f * (l[41] + l[46]) + cv::Point2f(0, 0.22f * static_cast<float>(face_frame(l).scale));
    const cv::Scalar skin = cv::mean(lab_photo(cv::Rect(cv::Point(below_eyes) - cv::Point(2, 2), cv::Size(5, 5))));
    const cv::Scalar hand = cv::mean(lab_covered, any);
    EXPECT_LT(std::hypot(hand[1] - skin[1], hand[2] - skin[2]), 12.0) << kFaces[i];
  }
}

TEST(EditObstacle, ABeardAroundVisibleLipsIsNoCover) {
  LandmarkDetector detector;
  cv::RNG rng(7);
  for (int i = 0; i < 6; ++i) {
    const cv::Mat photo = lfw_photo(i);
    const std::vector<DetectedFace> faces = detector.detect(photo);
    ASSERT_FALSE(faces.empty()) << kFaces[i];
    const Landmarks& l = faces[0].landmarks;
    // A grey, textured beard and moustache from the nose to below the chin, the lips
    // themselves left as they are.
    std::vector<cv::Point> lips, jaw;
    for (int k = 48; k <= 59; ++k) lips.push_back(cv::Point(cvRound(l[k].x), cvRound(l[k].y)));
    for (int k = 3; k <= 13; ++k) jaw.push_back(cv::Point(cvRound(l[k].x), cvRound(l[k].y + 6)));
    jaw.push_back(cv::Point(cvRound(l[35].x + 4), cvRound(l[33].y)));
    jaw.push_back(cv::Point(cvRound(l[31].x - 4), cvRound(l[33].y)));
    cv::Mat beard(photo.size(), CV_8U, cv::Scalar(0));
    cv::fillPoly(beard, std::vector<std::vector<cv::Point>>{jaw}, cv::Scalar(255));
    cv::fillPoly(beard, std::vector<std::vector<cv::Point>>{lips}, cv::Scalar(0));
    cv::Mat bearded = photo.clone();
    for (int y = 0; y < photo.rows; ++y)
      for (int x = 0; x < photo.cols; ++x)
        if (beard.at<unsigned char>(y, x)) bearded.at<cv::Vec3b>(y, x) = cv::Vec3b::all(static_cast<unsigned char>(rng.uniform(40, 140)));
    const MouthCover cover = mouth_cover(bearded, l);
    EXPECT_GT(cover.foreign, 0.35) << kFaces[i] << ": the beard should fill most of the mouth window";
    EXPECT_EQ(edit_obstacle(bearded, faces[0]), "") << kFaces[i];
  }
}

TEST(EditObstacle, TooSmallAndPartialFacesAreNamed) {
  const cv::Mat photo = lfw_photo(0);
  DetectedFace face;
  face.box = cv::Rect(10, 10, 20, 20);
  EXPECT_NE(edit_obstacle(photo, face).find("too small"), std::string::npos);
  face.box = cv::Rect(-54, 40, 120, 120);
  for (int i = 0; i < kLandmarkCount; ++i) face.landmarks[i] = cv::Point2f(-54.f + 2.f * i, 60.f + i);
  EXPECT_NE(edit_obstacle(photo, face).find("partial"), std::string::npos);
}

}  // namespace
}  // namespace emotune

namespace emotune {
namespace {

// The edited mouth keeps its fine detail: the default (bicubic) resampling holds the
// Laplacian variance of the mouth region at >= 0.9 of the photo's, above bilinear.
TEST(NaturalMouths, TheEditedMouthStaysSharp) {
  Photo photo;
  photo.pixels = test::astronaut_image();
  DetectedFace face;
  face.box = cv::Rect(179, 83, 88, 88);
  face.landmarks = test::astronaut_landmarks();
  const auto model = std::make_shared<const FaceModel>(test::synthetic_smile_model());
  FaceEditor editor(photo, model, {face});
  const cv::Rect mouth = mouth_region(face.landmarks);
  const double before = laplacian_variance(photo.pixels, mouth);
  ASSERT_GT(before, 0.0);
  ASSERT_EQ(editor.warp_settings().interpolation, cv::INTER_CUBIC);
  const double cubic = laplacian_variance(editor.render(1.5), mouth) / before;
  FlowWarpSettings warp = editor.warp_settings();
  warp.interpolation = cv::INTER_LINEAR;
  editor.set_warp_settings(warp);
  const double bilinear = laplacian_variance(editor.render(1.5), mouth) / before;
  EXPECT_GE(cubic, 0.9) << "bilinear: " << bilinear;
  EXPECT_GT(cubic, bilinear);
}

}  // namespace
}  // namespace emotune
