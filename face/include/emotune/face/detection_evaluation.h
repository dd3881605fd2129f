#pragma once
// The detection-and-editing protocol behind `emotune eval-detect` (docs/EVALUATION.md
// "Face detection and editing"): LFW photos made into the pictures people take (faces
// shrunk onto a larger canvas, tight crops, mouths covered by a patch or a microphone) and
// whether the detector finds their face and the editor leaves it alone or edits it; and
// how sharp an edited face stays.
//
// Thread safety: free functions on their arguments; they may run on many threads at once.
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include <opencv2/core.hpp>

#include "emotune/core/parallel.h"
#include "emotune/face/face_model.h"
#include "emotune/face/landmark_detector.h"

namespace emotune {

enum class Occluder { kPatch, kMicrophone, kHand };
constexpr int kOccluderCount = 3;
const char* to_string(Occluder occluder);  // "patch", "microphone", "hand"

// `photo` with its mouth covered by `occluder` (landmarks: the face's): kPatch, a flat blue-grey
// rectangle 1.6 x 0.8 eye distances (a mask's front, a sticker); kMicrophone, a dark disc
// 0.8 eye distances wide over the lower lip; kHand, the face's own skin colour (sampled
// under the eyes), shaded and with a soft shadowed edge, over the corner of the mouth on
// the image's left and the third of the lips beside it (fingers laid on the mouth from the
// side: a cover with no foreign colour). `photo` is not changed (the result is a copy).
// Throws InvalidArgument (face_frame) when the eyes coincide or a landmark is not finite.
cv::Mat cover_mouth(const cv::Mat& photo, const Landmarks& landmarks, Occluder occluder);

// Where an edit moves most: the lips' bounding box (48-59) grown by a quarter of the eye
// distance on every side. Throws as cover_mouth.
cv::Rect mouth_region(const Landmarks& landmarks);

// The variance of the Laplacian of `image`'s grey inside `region`: how much fine detail
// it holds (a blur lowers it). 0 when `region` within the image is narrower or lower
// than 3 pixels. Any depth detection_image takes, 1, 3 or 4 channels (else InvalidArgument).
double laplacian_variance(const cv::Mat& image, const cv::Rect& region);

struct DetectionEvaluationSettings {
  int limit = 400;                       // LFW photos, evenly spaced over the sorted list
  std::uint64_t seed = 1;                // canvas positions and crop sizes
  std::vector<int> face_widths = {40, 60, 90};  // face box widths on the canvas
  double crop_least = 1.0, crop_most = 1.2;     // tight crops: box width times this
  int crop_side_least = 60, crop_side_most = 150;  // ... shown at this many pixels
  double delta = 1.0;                    // the edit whose sharpness is measured
  int jobs = 0;                          // threads (<= 0: one per core)
};

struct DetectionEvaluation {
  int photos = 0;                   // LFW photos whose face the detector finds as they are
  std::vector<int> found_at_width;  // per face_widths: faces found again on the canvas
  int crops_found = 0;              // tight crops whose face is found
  int skipped_unoccluded = 0;       // of `photos`: faces the editor would leave alone as they are
  int covered[kOccluderCount] = {};          // per Occluder: covered faces still detected
  int covered_skipped[kOccluderCount] = {};  // ... and left alone
  // The edit by `delta` of each photo's face: Laplacian variance of its mouth_region
  // after / before, over the faces the editor edits (median and 5th percentile).
  double sharpness_median = 0.0, sharpness_p5 = 0.0;
};

// Runs the protocol on `files` (relative to `images`) with clones of `detector` and, for
// the sharpness, `model` (null: no sharpness). At most `limit` of `files`, evenly spaced;
// the result is the same for any `jobs`. A photo that fails (unreadable, or any error
// while it is measured) is left out; nothing is thrown for one.
DetectionEvaluation evaluate_detection(const std::string& images, const std::vector<std::string>& files,
                                       const LandmarkDetector& detector, std::shared_ptr<const FaceModel> model,
                                       const DetectionEvaluationSettings& settings,
                                       const ProgressCallback& progress = {});

}  // namespace emotune
