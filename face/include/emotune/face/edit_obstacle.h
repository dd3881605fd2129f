#pragma once
// Why a detected face should not be edited: too small to warp well, cut by the photo's
// border, or its mouth covered (a mask, a hand, a microphone). FaceEditor leaves such a
// face as it is unless forced, and the front ends report the reason (docs/editing.md
// "Faces found and faces left alone"). Free functions; they may run on many threads at once.
#include <string>

#include <opencv2/core.hpp>

#include "emotune/face/landmark_detector.h"

namespace emotune {

// Faces narrower than this (detector box, pixels) are too small to edit well: a warp of
// a mouth a dozen pixels wide moves whole pixels, and the detector's re-fit is noise.
constexpr int kMinEditableFaceWidth = 32;

// How the lower face looks against the face's own skin (a colour photo's CIE Lab a*b*
// plane; the skin is sampled under the eyes and between the brows, which masks and hands
// over the mouth leave free).
struct MouthCover {
  bool colour = false;  // the skin has colour enough to compare (false: a grey photo, no verdict)
  // The fraction of the mouth window (the lips and a margin around them) whose colour is
  // foreign to skin and lips: far from the skin's a*b* other than redder (lips are redder
  // than skin; masks are white, blue or black, microphones grey).
  double foreign = 0.0;
  // The fraction of the lips' own polygon (48-59) redder than the skin: lips show, a hand
  // of the skin's colour does not.
  double lip_red = 0.0;
  // How far the lips' median colour lies from that of a ring of skin around them (Lab,
  // lightness at half weight): lips stand out, a hand laid over the mouth does not.
  double lip_contrast = 0.0;
  // The fraction of the lips' own polygon whose colour is foreign (as for `foreign`): a
  // cover takes over the lips, a beard or stubble around them does not.
  double lip_foreign = 0.0;
};

// Measures MouthCover for a face with these landmarks in `image` (8-bit BGR or BGRA;
// grey or 16-bit images give colour = false). Reads only the pixels around the face.
// Throws InvalidArgument (face_frame) for a colour image when the eyes coincide or a
// landmark is not finite.
MouthCover mouth_cover(const cv::Mat& image, const Landmarks& landmarks);

// The reason a face should be left unedited, or an empty string: "too small to edit
// (N px wide, at least 32)"; "partial: part of the face is outside the photo" (an inner
// landmark, iBUG 17-67, outside the image: the warp would move points it cannot see);
// "mouth covered (foreign colour over F % of the lips)" (foreign > 0.3 and lip_foreign >
// 0.6 together) or "mouth covered (no lips seen)" (lip_red < 0.02 and lip_contrast < 2
// together) from mouth_cover. `image` is the 8-bit photo the face was found in (detection_image).
// Throws as mouth_cover (only when the first two checks pass).
std::string edit_obstacle(const cv::Mat& image, const DetectedFace& face);

}  // namespace emotune
