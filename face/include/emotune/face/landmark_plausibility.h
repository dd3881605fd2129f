#pragma once
// Landmark plausibility rules: what an edit's moved landmarks may not do to a face, whatever
// the model asks (docs/editing.md). Each rule takes the face's `detected` landmarks and the
// `moved` ones an edit asks for, and moves points of `moved` back until the rule holds.
// FaceEditor::moved_landmarks applies them; each moves only the points it names.
//
// "Down the face" is perpendicular to the eye line (face_frame of `detected`), "across" is
// along it; "eye distances" are face_frame(detected).scale. Indices are iBUG 68 (ibug68.h).
//
// Requires (every rule): `detected` and `moved` finite, the eyes of `detected` apart
// (face_frame). Throws: InvalidArgument from face_frame when they are not (keep_eyes_open
// reads no frame and throws nothing).
// Thread safety: free functions on their arguments; any number may run at once.
#include "emotune/face/landmark_detector.h"

namespace emotune {

// The models' happiest faces squint, which a warp can only render as crushed eyes.
// Ensures: each eye's opening (each pair of ibug68::kEyelidPairs, measured along its
// detected upper-to-lower direction) lies within 0.7-1.3 times its `detected` opening; a
// pair outside is moved along that direction about its middle. Lid pairs that coincide
// in `detected` are left as they are.
void keep_eyes_open(const Landmarks& detected, Landmarks& moved);

// Crossed lips would make the warp fold, and then be damped away.
// Ensures: each pair of inner lip points (ibug68::kInnerLipPairs) of `moved` opens down
// the face by >= 0, or by >= the `detected` opening when that is negative; a pair that
// does not is moved down the face about its middle.
void keep_lips_apart(const Landmarks& detected, Landmarks& moved);

// For a less happy edit: keeps the mouth from rounding into an "o" (the model's low tail,
// learnt from talking faces, narrows the mouth and opens it down the face).
// Ensures, in this order:
// - each facing pair of inner and outer lip points (ibug68::kInnerLipPairs,
//   kOuterLipPairs) opens down the face at most as far as in `detected`, both points moved
//   about their middle;
// - no mouth corner (48, 54) ends above the lips' middle (51, 57) down the face: a corner
//   that would is moved down to it, the outer lip points beside it (49, 59; 53, 55) half
//   as far;
// - the mouth narrows (48-54 across the face) by at most twice as much as its corners
//   drop below the lips' middle, and never widens: the motion of the mouth points (48-67)
//   across the face, about its mean, is scaled down to that.
// Every constraint is on the displacement's direction, so it holds alike at any gain.
void keep_mouth_from_rounding(const Landmarks& detected, Landmarks& moved);

// For a happier edit: a mouth closed in `detected` stays closed, wider and with its corners
// up as the model asks. A warp cannot show teeth the photo does not have: it stretches the
// closed lips into a flat patch.
// Ensures: per lip column (inner pair k of ibug68::kInnerLipPairs with outer pair k of
// kOuterLipPairs), the widening of the inner opening down the face is kept whole from a
// detected opening of 0.20 eye distances on (teeth showing), cut to 0.02 eye distances
// below 0.03, smoothly in between; both lips move back about their middle, inner and
// outer points alike, so they keep their thickness. A narrowing is left as it is.
void keep_closed_mouth_closed(const Landmarks& detected, Landmarks& moved);

}  // namespace emotune
