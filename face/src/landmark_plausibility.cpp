#include "emotune/face/landmark_plausibility.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include "emotune/face/face_features.h"
#include "emotune/face/ibug68.h"

namespace emotune {

using ibug68::FacingPair;

namespace {
// Moves both points of `pair` of `moved` along `unit` about their middle so that their
// opening along it, (moved[lower] - moved[upper]) . unit, lies in [least, most].
void clamp_opening(Landmarks& moved, const FacingPair& pair, const cv::Point2f& unit, double least, double most) {
  const double after = (moved[pair.lower] - moved[pair.upper]).dot(unit);
  const double wanted = std::clamp(after, least, most);
  if (wanted == after) return;
  const cv::Point2f correction = unit * static_cast<float>(0.5 * (wanted - after));
  moved[pair.upper] -= correction;
  moved[pair.lower] += correction;
}

// Down the face of `frame`: perpendicular to the eye line.
cv::Point2f down_the_face(const FaceFrame& frame) {
  return {static_cast<float>(-frame.sin_angle), static_cast<float>(frame.cos_angle)};
}
}  // namespace

void keep_eyes_open(const Landmarks& detected, Landmarks& moved) {
  constexpr double kLeast = 0.7, kMost = 1.3;
  for (const FacingPair& lid : ibug68::kEyelidPairs) {
    const cv::Point2f across = detected[lid.lower] - detected[lid.upper];
    const double before = cv::norm(across);
    if (before <= 0) continue;
    // The opening along the detected upper-to-lower direction: negative once the lids cross.
    clamp_opening(moved, lid, across * static_cast<float>(1.0 / before), kLeast * before, kMost * before);
  }
}

void keep_lips_apart(const Landmarks& detected, Landmarks& moved) {
  // Down the face, perpendicular to the eye line: a closed mouth has no direction of its own.
  const cv::Point2f down = down_the_face(face_frame(detected));
  for (const FacingPair& lip : ibug68::kInnerLipPairs) {
    const double before = (detected[lip.lower] - detected[lip.upper]).dot(down);
    clamp_opening(moved, lip, down, std::min(before, 0.0), std::numeric_limits<double>::infinity());
  }
}

void keep_mouth_from_rounding(const Landmarks& detected, Landmarks& moved) {
  using ibug68::kLeftMouthCorner, ibug68::kRightMouthCorner, ibug68::kLowerLipMiddle, ibug68::kUpperLipMiddle;
  const FaceFrame frame = face_frame(detected);
  const cv::Point2f across(static_cast<float>(frame.cos_angle), static_cast<float>(frame.sin_angle));
  const cv::Point2f down(-across.y, across.x);
  for (const auto* pairs : {&ibug68::kInnerLipPairs, &ibug68::kOuterLipPairs})
    for (const FacingPair& lip : *pairs) {
      const double before = (detected[lip.lower] - detected[lip.upper]).dot(down);
      clamp_opening(moved, lip, down, -std::numeric_limits<double>::infinity(), before);
    }
  const auto shift = [&](int i, const cv::Point2f& axis) { return (moved[i] - detected[i]).dot(axis); };
  // No corner rises above the lips' middle (where the regressor's curve turns back, its
  // less happy displacement lifts them); the outer lip points beside it follow half way.
  const double middle = 0.5 * (shift(kUpperLipMiddle, down) + shift(kLowerLipMiddle, down));
  for (const ibug68::MouthCorner& corner : ibug68::kMouthCorners) {
    const double rise = middle - shift(corner.corner, down);
    if (rise <= 0) continue;
    moved[corner.corner] += down * static_cast<float>(rise);
    for (int i : {corner.upper, corner.lower}) moved[i] += down * static_cast<float>(0.5 * rise);
  }
  // How far the corners drop below the lips' middle, and how much narrower the mouth gets.
  const double drop = 0.5 * (shift(kRightMouthCorner, down) + shift(kLeftMouthCorner, down)) -
                      0.5 * (shift(kUpperLipMiddle, down) + shift(kLowerLipMiddle, down));
  const double loss = shift(kRightMouthCorner, across) - shift(kLeftMouthCorner, across);  // how much narrower
  // Twice the drop, the proportion of the model's own smiles (wider by about twice as much
  // as the corners rise): at once the drop, the D = -2 ratio fell by 0.03 (docs/design/closed-loop-calibration.md).
  const double allowed = 2.0 * std::max(drop, 0.0);
  if (loss <= allowed && loss >= 0) return;
  // The mouth points' motion across the face, about its mean, scaled by `keep`.
  const double keep = loss > 0 ? allowed / loss : 0.0;
  constexpr ibug68::Range kMouth = ibug68::kMouth;
  double mean = 0;
  for (int i = kMouth.first; i <= kMouth.last; ++i) mean += shift(i, across) / static_cast<double>(kMouth.size());
  for (int i = kMouth.first; i <= kMouth.last; ++i)
    moved[i] -= across * static_cast<float>((1.0 - keep) * (shift(i, across) - mean));
}

void keep_closed_mouth_closed(const Landmarks& detected, Landmarks& moved) {
  // In eye distances: closed below kClosed, open from kOpen on, parted by at most kParted when closed.
  constexpr double kClosed = 0.03, kOpen = 0.20, kParted = 0.02;
  const FaceFrame frame = face_frame(detected);
  const cv::Point2f down = down_the_face(frame);
  for (std::size_t k = 0; k < ibug68::kInnerLipPairs.size(); ++k) {
    // A lip column: the inner pair and the outer pair around it.
    const FacingPair inner = ibug68::kInnerLipPairs[k], outer = ibug68::kOuterLipPairs[k];
    const double before = (detected[inner.lower] - detected[inner.upper]).dot(down);
    const double wider = (moved[inner.lower] - moved[inner.upper]).dot(down) - before;
    if (wider <= 0) continue;
    const double t = std::clamp((before / frame.scale - kClosed) / (kOpen - kClosed), 0.0, 1.0);
    const double open = t * t * (3 - 2 * t);
    const double excess = wider - std::min(wider, kParted * frame.scale + open * wider);
    if (excess <= 0) continue;
    // Both lips move back about their middle, keeping their thickness.
    const cv::Point2f half = down * static_cast<float>(0.5 * excess);
    moved[inner.upper] += half, moved[outer.upper] += half;
    moved[inner.lower] -= half, moved[outer.lower] -= half;
  }
}

}  // namespace emotune
