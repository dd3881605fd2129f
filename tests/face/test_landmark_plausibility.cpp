// The landmark plausibility rules on synthetic faces built point by point, upright and
// tilted: each rule works down the face (perpendicular to the eye line), not down the
// image, holds its bound exactly, and moves no point it does not name.
#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <set>

#include "emotune/face/face_features.h"
#include "emotune/face/ibug68.h"
#include "emotune/face/landmark_plausibility.h"

using namespace emotune;
using ibug68::FacingPair;

namespace {

constexpr double kPi = 3.14159265358979323846;
constexpr float kEyeDistance = 100.0f;  // pixels

// A face in eye distances (x right, y down; the eyes' centres at (-0.5, 0) and (0.5, 0),
// the mouth's at (0, 1)) with lips `inner_opening` apart at their middle, turned by `tilt`
// degrees in the image and scaled to kEyeDistance pixels. Lips and eyes are ellipses whose
// points follow the iBUG order: corner, upper points, corner, lower points.
Landmarks synthetic_face(double tilt, double inner_opening) {
  Landmarks p{};
  const auto ellipse = [&](ibug68::Range range, double cx, double cy, double a, double b) {
    for (int k = 0; k < range.size(); ++k) {
      const double t = kPi - 2 * kPi * k / range.size();
      p[range.first + k] = cv::Point2f(static_cast<float>(cx + a * std::cos(t)), static_cast<float>(cy - b * std::sin(t)));
    }
  };
  for (int k = 0; k <= 16; ++k) {  // the jaw: a U from the right temple to the left
    const double t = kPi - kPi * k / 16;
    p[k] = cv::Point2f(static_cast<float>(0.9 * std::cos(t)), static_cast<float>(0.4 + 0.9 * std::sin(kPi * k / 16)));
  }
  for (int k = 0; k < 5; ++k) {
    p[ibug68::kRightBrow.first + k] = cv::Point2f(-0.8f + 0.1f * static_cast<float>(k), -0.3f);
    p[ibug68::kLeftBrow.first + k] = cv::Point2f(0.4f + 0.1f * static_cast<float>(k), -0.3f);
  }
  for (int k = 0; k < 4; ++k) p[27 + k] = cv::Point2f(0.0f, 0.1f + 0.13f * static_cast<float>(k));  // the bridge
  for (int k = 0; k < 5; ++k) p[ibug68::kNostrils.first + k] = cv::Point2f(-0.12f + 0.06f * static_cast<float>(k), 0.6f);
  ellipse(ibug68::kRightEye, -0.5, 0.0, 0.15, 0.06);
  ellipse(ibug68::kLeftEye, 0.5, 0.0, 0.15, 0.06);
  ellipse(ibug68::kOuterLips, 0.0, 1.0, 0.4, 0.1 + 0.5 * inner_opening);
  ellipse(ibug68::kInnerLips, 0.0, 1.0, 0.3, 0.5 * inner_opening);
  const double c = std::cos(tilt * kPi / 180), s = std::sin(tilt * kPi / 180);
  for (cv::Point2f& q : p)
    q = cv::Point2f(static_cast<float>(300 + kEyeDistance * (c * q.x - s * q.y)),
                    static_cast<float>(300 + kEyeDistance * (s * q.x + c * q.y)));
  return p;
}

// Down the face of `face`: perpendicular to its eye line.
cv::Point2f down_of(const Landmarks& face) {
  const FaceFrame frame = face_frame(face);
  return {static_cast<float>(-frame.sin_angle), static_cast<float>(frame.cos_angle)};
}

double opening(const Landmarks& p, const FacingPair& pair, const cv::Point2f& along) {
  return (p[pair.lower] - p[pair.upper]).dot(along);
}

}  // namespace

TEST(LandmarkPlausibility, TheSyntheticFaceIsTurnedAsAsked) {
  const FaceFrame frame = face_frame(synthetic_face(30, 0.05));
  EXPECT_NEAR(frame.scale, kEyeDistance, 1e-3);
  EXPECT_NEAR(std::atan2(frame.sin_angle, frame.cos_angle) * 180 / kPi, 30, 1e-4);
}

// A lower lid pushed above the upper one (crossed) opens to 0.7 of its opening again, one
// pulled far away comes back to 1.3 of it, along the lid pair's own direction.
TEST(LandmarkPlausibility, EyesStayOpenOnATiltedFace) {
  const Landmarks detected = synthetic_face(25, 0.05);
  const cv::Point2f down = down_of(detected);
  Landmarks squint = detected, wide = detected;
  for (const FacingPair& lid : ibug68::kEyelidPairs) {
    squint[lid.lower] -= down * 20.0f;  // the opening is about 10 px: now crossed
    wide[lid.lower] += down * 20.0f;
  }
  keep_eyes_open(detected, squint);
  keep_eyes_open(detected, wide);
  for (const FacingPair& lid : ibug68::kEyelidPairs) {
    const cv::Point2f across = detected[lid.lower] - detected[lid.upper];
    const double before = cv::norm(across);
    const cv::Point2f unit = across * static_cast<float>(1 / before);
    EXPECT_NEAR(opening(squint, lid, unit), 0.7 * before, 1e-3) << lid.upper;
    EXPECT_NEAR(opening(wide, lid, unit), 1.3 * before, 1e-3) << lid.upper;
  }
}

// Crossed inner lips are set apart down the face. Measured down the image instead, a 30
// degree tilt would leave them crossed by a quarter of the crossing.
TEST(LandmarkPlausibility, InnerLipsAreUncrossedDownTheTiltedFace) {
  const Landmarks detected = synthetic_face(30, 0.04);
  const cv::Point2f down = down_of(detected);
  Landmarks crossed = detected;
  for (const FacingPair& lip : ibug68::kInnerLipPairs) crossed[lip.upper] += down * 12.0f;  // 4 px apart: crossed by 8
  const Landmarks asked = crossed;
  keep_lips_apart(detected, crossed);
  for (const FacingPair& lip : ibug68::kInnerLipPairs) {
    EXPECT_NEAR(opening(crossed, lip, down), 0.0, 1e-3) << lip.upper;
    // Both points moved, about their middle.
    const cv::Point2f middle = 0.5f * (crossed[lip.upper] + crossed[lip.lower]);
    const cv::Point2f asked_middle = 0.5f * (asked[lip.upper] + asked[lip.lower]);
    EXPECT_NEAR(cv::norm(middle - asked_middle), 0.0, 1e-3) << lip.upper;
  }
}

// A closed mouth asked to part by 0.1 eye distances parts by 0.02, both lips moved with
// their outer points (thickness kept); one open by 0.25 (teeth showing) opens as asked; one
// in between keeps part of the widening; a narrowing is left alone.
TEST(LandmarkPlausibility, AClosedMouthStaysClosedAnOpenOneOpens) {
  const auto part = [](const Landmarks& detected, float by) {
    Landmarks moved = detected;
    const cv::Point2f down = down_of(detected);
    for (std::size_t k = 0; k < ibug68::kInnerLipPairs.size(); ++k)
      for (int i : {ibug68::kInnerLipPairs[k].lower, ibug68::kOuterLipPairs[k].lower}) moved[i] += down * by;
    return moved;
  };
  const float asked = 0.1f * kEyeDistance;
  for (double tilt : {0.0, -20.0}) {
    const Landmarks closed = synthetic_face(tilt, 0.0);
    const cv::Point2f down = down_of(closed);
    Landmarks moved = part(closed, asked);
    keep_closed_mouth_closed(closed, moved);
    for (std::size_t k = 0; k < ibug68::kInnerLipPairs.size(); ++k) {
      const FacingPair inner = ibug68::kInnerLipPairs[k], outer = ibug68::kOuterLipPairs[k];
      EXPECT_NEAR(opening(moved, inner, down) - opening(closed, inner, down), 0.02 * kEyeDistance, 1e-3) << tilt;
      // The upper lip moved down by half the excess, the lower one up by as much, each with its outer point.
      const double half = 0.5 * (asked - 0.02 * kEyeDistance);
      EXPECT_NEAR((moved[inner.upper] - closed[inner.upper]).dot(down), half, 1e-3) << tilt;
      EXPECT_NEAR((moved[outer.upper] - closed[outer.upper]).dot(down), half, 1e-3) << tilt;
      EXPECT_NEAR((moved[outer.lower] - moved[inner.lower]).dot(down), (closed[outer.lower] - closed[inner.lower]).dot(down),
                  1e-3)
          << tilt;
    }
  }
  const Landmarks open = synthetic_face(10, 0.25);
  Landmarks opened = part(open, asked);
  const Landmarks opened_asked = opened;
  keep_closed_mouth_closed(open, opened);
  EXPECT_EQ(opened, opened_asked);

  // Half way from closed (0.03) to open (0.20) the smoothstep keeps half the widening.
  const Landmarks ajar = synthetic_face(0, 0.115);
  Landmarks ajar_moved = part(ajar, asked);
  keep_closed_mouth_closed(ajar, ajar_moved);
  const FacingPair middle = ibug68::kInnerLipPairs[1];
  const double widening = opening(ajar_moved, middle, down_of(ajar)) - opening(ajar, middle, down_of(ajar));
  EXPECT_NEAR(widening, 0.02 * kEyeDistance + 0.5 * asked, 1e-2);

  Landmarks narrower = part(open, -5.0f);
  const Landmarks narrower_asked = narrower;
  keep_closed_mouth_closed(open, narrower);
  EXPECT_EQ(narrower, narrower_asked);
}

// A less happy edit on a tilted face: lips opened down the face are closed back to their
// detected opening, a corner lifted above the lips' middle comes down to it.
TEST(LandmarkPlausibility, ALessHappyMouthDoesNotRoundOrLiftItsCornersWhenTilted) {
  const Landmarks detected = synthetic_face(-30, 0.05);
  const cv::Point2f down = down_of(detected);
  Landmarks moved = detected;
  for (const auto* pairs : {&ibug68::kInnerLipPairs, &ibug68::kOuterLipPairs})
    for (const FacingPair& lip : *pairs) moved[lip.lower] += down * 6.0f;
  moved[ibug68::kRightMouthCorner] -= down * 4.0f;
  keep_mouth_from_rounding(detected, moved);
  for (const auto* pairs : {&ibug68::kInnerLipPairs, &ibug68::kOuterLipPairs})
    for (const FacingPair& lip : *pairs) EXPECT_LE(opening(moved, lip, down), opening(detected, lip, down) + 1e-3) << lip.upper;
  const auto shift = [&](int i) { return (moved[i] - detected[i]).dot(down); };
  const double middle = 0.5 * (shift(ibug68::kUpperLipMiddle) + shift(ibug68::kLowerLipMiddle));
  EXPECT_GE(shift(ibug68::kRightMouthCorner), middle - 1e-3);
}

// Every rule leaves the points it does not name exactly as they were, and a plausible
// change exactly as it is.
TEST(LandmarkPlausibility, EachRuleMovesOnlyItsOwnPoints) {
  const Landmarks detected = synthetic_face(15, 0.05);
  std::mt19937_64 rng(3);
  std::normal_distribution<float> jitter(0.0f, 6.0f);
  Landmarks asked = detected;
  for (cv::Point2f& p : asked) p += cv::Point2f(jitter(rng), jitter(rng));
  // Whatever the jitter did: an eye shut, the lips crossed and parted, the mouth narrowed.
  const cv::Point2f down = down_of(detected);
  asked[ibug68::kEyelidPairs[0].lower] -= down * 30.0f;
  asked[ibug68::kInnerLipPairs[1].upper] += down * 30.0f;
  asked[ibug68::kInnerLipPairs[2].lower] += down * 30.0f;
  std::set<int> lids, inner_lips, lip_columns, mouth;
  for (const FacingPair& lid : ibug68::kEyelidPairs) lids.insert({lid.upper, lid.lower});
  for (const FacingPair& lip : ibug68::kInnerLipPairs) inner_lips.insert({lip.upper, lip.lower});
  lip_columns = inner_lips;
  for (const FacingPair& lip : ibug68::kOuterLipPairs) lip_columns.insert({lip.upper, lip.lower});
  for (int i = ibug68::kMouth.first; i <= ibug68::kMouth.last; ++i) mouth.insert(i);
  const struct {
    const char* name;
    void (*rule)(const Landmarks&, Landmarks&);
    const std::set<int>& points;
  } rules[] = {{"keep_eyes_open", keep_eyes_open, lids},
               {"keep_lips_apart", keep_lips_apart, inner_lips},
               {"keep_closed_mouth_closed", keep_closed_mouth_closed, lip_columns},
               {"keep_mouth_from_rounding", keep_mouth_from_rounding, mouth}};
  for (const auto& r : rules) {
    Landmarks moved = asked;
    r.rule(detected, moved);
    EXPECT_NE(moved, asked) << r.name << " had something to correct";
    for (int i = 0; i < kLandmarkCount; ++i)
      if (!r.points.count(i)) {
        EXPECT_EQ(moved[i], asked[i]) << r.name << ", point " << i;
      }
    Landmarks unchanged = detected;
    r.rule(detected, unchanged);
    EXPECT_EQ(unchanged, detected) << r.name;
  }
}
