#pragma once
// The iBUG 300-W numbering of the 68 landmarks (LandmarkDetector's order) by name: the
// regions, and the points and pairs of points the face code reads. "Right" and "left"
// are the person's: the right eye (36-41) is on the image's left in a frontal photo.
//
// Thread safety: constants only.
#include <array>

namespace emotune::ibug68 {

// Landmarks first..last, both included.
struct Range {
  int first, last;
  constexpr int size() const { return last - first + 1; }
  constexpr bool contains(int i) const { return i >= first && i <= last; }
};

constexpr Range kJaw{0, 16};
constexpr Range kRightBrow{17, 21};
constexpr Range kLeftBrow{22, 26};
constexpr Range kNose{27, 35};
constexpr Range kNostrils{31, 35};  // the nose's lower edge
constexpr Range kRightEye{36, 41};
constexpr Range kLeftEye{42, 47};
constexpr Range kOuterLips{48, 59};
constexpr Range kInnerLips{60, 67};
constexpr Range kMouth{48, 67};          // outer and inner lips
constexpr Range kBrowsToMouth{17, 67};   // every point but the jaw line
constexpr Range kRightLowerLid{40, 41};  // the lower lid points of each eye
constexpr Range kLeftLowerLid{46, 47};

constexpr int kRightBrowInnerEnd = 21, kLeftBrowInnerEnd = 22;  // beside the nose
constexpr int kRightMouthCorner = 48, kLeftMouthCorner = 54;    // the outer lips'
constexpr int kRightInnerMouthCorner = 60, kLeftInnerMouthCorner = 64;
constexpr int kUpperLipMiddle = 51, kLowerLipMiddle = 57;  // outer lips, on the face's midline

// Two points facing each other across an opening, as the face shows them upright.
struct FacingPair {
  int upper, lower;
};
constexpr std::array<FacingPair, 4> kEyelidPairs = {{{37, 41}, {38, 40}, {43, 47}, {44, 46}}};
// The lips' facing points, from the right column to the left: pair k of the inner lips and
// pair k of the outer ones form one column.
constexpr std::array<FacingPair, 3> kInnerLipPairs = {{{61, 67}, {62, 66}, {63, 65}}};
constexpr std::array<FacingPair, 3> kOuterLipPairs = {{{50, 58}, {51, 57}, {52, 56}}};

// A mouth corner and the outer lip points beside it.
struct MouthCorner {
  int corner, upper, lower;
};
constexpr std::array<MouthCorner, 2> kMouthCorners = {{{kRightMouthCorner, 49, 59}, {kLeftMouthCorner, 53, 55}}};

// The 49 inner points: brows, nose, eyes and lips (17-67) without the inner mouth corners
// 60 and 64, which nearly coincide with the outer ones (48, 54). The face features
// describe them and an edit moves them.
constexpr bool is_inner_point(int i) {
  return kBrowsToMouth.contains(i) && i != kRightInnerMouthCorner && i != kLeftInnerMouthCorner;
}

}  // namespace emotune::ibug68
