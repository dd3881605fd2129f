#pragma once
// MouthTexture: how the appearance of the lower face changes with strength, so that an edit
// changes the pixels' shading along with the landmarks' shape (a prototype texture
// transform: Rowland & Perrett 1995; Tiddeman, Burt & Perrett 2001). A warp alone gives a
// mouth the shape of a smile but not its look (no teeth brightening, no cheek shading).
//
// The texture lives in the mouth crop of mouth_patch (mouth_appearance.h), made shape-free
// by a thin-plate spline that puts the nose-bottom and lip points on their mean positions:
// per crop pixel, the standardized grey level (the crop's own mean 0, standard deviation 1)
// is regressed on the face's strength over the training faces. An edit adds the change for
// its strength change, warped from the mean shape onto the edited landmarks.
//
// A value type; every const member may be called from many threads at once.
#include <vector>

#include <opencv2/core.hpp>

#include "emotune/core/model_io.h"
#include "emotune/face/landmark_detector.h"

namespace emotune {

// The points that place the texture: nose bottom (iBUG 31-35), outer lips (48-59) and
// inner lips without the corners (61-63, 65-67).
inline constexpr int kTexturePointCount = 5 + 12 + 6;
// The texture points of `landmarks` in mouth_patch's crop coordinates (kTexturePointCount
// of them). Throws InvalidArgument as mouth_crop_transform.
std::vector<cv::Point2f> texture_points(const Landmarks& landmarks);

// A value (cheap to copy: the change matrix is shared); apply() is const and may run on
// many threads at once on different images.
struct MouthTexture {
  std::vector<cv::Point2f> mean_shape;  // kTexturePointCount points in crop coordinates
  cv::Mat change;  // CV_32F, kMouthPatchHeight x kMouthPatchWidth: standardized grey change
                   // per unit of strength in the mean shape, 0 on the crop's border band

  bool empty() const { return change.empty(); }
  // Adds the change for `strength_change` to `image` for a face with `landmarks` in it
  // (where the edit put them): each crop pixel's change times `contrast` (the grey-level
  // standard deviation of the face's crop, 8-bit units; 1/255 of the full range per unit)
  // moves each value in the logistic domain, any depth (8U, 16U, 32F in 0..1):
  // logit(u') = logit(u) + 4 d, exactly the change d at mid-grey and less towards black and
  // white (black and white stay), so nothing is blown out or crushed and dark cavities stay
  // dark. In colour, every channel shifts by the luma change (BT.601) that moving each
  // channel so would give: the grey level changes as for a grey photo, the chroma stays
  // (red lips stay red). Between the moved inner lips (60-67, feathered by a crop pixel)
  // the learnt teeth brightening follows what each pixel shows: teeth (brighter than the
  // window's mean grey, little saturated) take it in full for strength_change > 0, and are
  // not darkened for strength_change < 0 (a less happy mouth shows fewer teeth, as the lips
  // close over them, not darker ones); anything else there (lips or beard stretched into
  // an opening, a dark cavity) takes none of the brightening and the whole darkening.
  // For strength_change > 0 the learnt darkening (nasolabial folds, mouth corners) is
  // applied 1.5 times. A 4th (alpha) channel is not touched. Only pixels inside `region`
  // change. strength_change = 0 or an empty texture changes nothing. Throws
  // InvalidArgument when the landmarks give no crop (mouth_crop_transform).
  void apply(cv::Mat& image, const Landmarks& landmarks, double strength_change, double contrast,
             const cv::Rect& region) const;
};

// A less happy face's smile folds soften as its cheeks drop; a warp only moves them, and a
// mouth it narrows drags them into dark kinks beside the corners. Lifts the thin dark lines
// (a grey closing of radius 0.06 eye distances minus the grey) by `amount` (0..1) of their
// depth in a band from each nose wing (31, 35) to beyond and below its mouth corner (48, 54)
// of `landmarks` (where the edit put them), feathered, never on the lips; broad shading and
// anything lighter than its surroundings stay. Every colour channel is lifted by the grey
// lift (the chroma stays); any depth (8U, 16U, 32F in 0..1), a 4th (alpha) channel is not
// touched. Only pixels inside `region` change; amount <= 0 changes nothing. Throws
// InvalidArgument as face_frame.
void relax_smile_folds(cv::Mat& image, const Landmarks& landmarks, double amount, const cv::Rect& region);

// `patch` (mouth_patch of a face with `landmarks`) warped to `mean_shape` (CV_32F crop).
// Throws InvalidArgument for a patch that is not a 48 x 32 CV_8UC1 crop, and as
// mouth_crop_transform.
cv::Mat shape_free_patch(const cv::Mat& patch, const Landmarks& landmarks, const std::vector<cv::Point2f>& mean_shape);

// The grey-level standard deviation of a mouth_patch crop (at least 1).
double patch_contrast(const cv::Mat& patch);

struct MouthTextureTrainer {
  double smoothing = 1.0;  // Gaussian sigma, crop pixels, on the learned change (its noise)
  int feather = 5;         // crop pixels over which the change fades to 0 at the border
  int jobs = 0;            // threads for the shape-free crops (0: all cores); same result for any

  // From faces i with mouth_patch crops patches[i], landmarks[i] and strengths[i] (sizes
  // equal, >= 2 faces, strengths not all equal; else InvalidArgument, also as
  // shape_free_patch): the mean shape and the per-pixel least-squares slope of the
  // standardized shape-free grey level on strength. The same result for any `jobs`.
  MouthTexture train(const std::vector<cv::Mat>& patches, const std::vector<Landmarks>& landmarks,
                     const std::vector<double>& strengths) const;
};

void write_mouth_texture(cv::FileStorage& fs, const std::string& key, const MouthTexture& t);
// Throws ModelFormatError (via `r`) on a wrong size or non-finite values.
MouthTexture read_mouth_texture(const ModelReader& r);

}  // namespace emotune
