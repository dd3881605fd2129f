#pragma once
// The mouth's appearance, for rankers that look at pixels as well as landmarks: an aligned
// grey crop of the mouth (small enough to cache for a whole data set) and a descriptor of it.
// Free functions; they may run on many threads at once.
#include <opencv2/core.hpp>

#include "emotune/core/types.h"
#include "emotune/face/landmark_detector.h"

namespace emotune {

// The crop: the face mapped by the affine transform that puts the eye centres (points 36-41,
// 42-47) and the mouth centre (48-59) at fixed places of a 96 x 96 face (eyes 36 px apart,
// mouth 36 px below them), and the 48 x 32 window around the mouth cut out of it.
constexpr int kMouthPatchWidth = 48;
constexpr int kMouthPatchHeight = 32;
// HOG of the crop (8 px cells, 16 px blocks, 9 bins: 540 values) and the crop shrunk to
// 24 x 16, standardized to mean 0 and standard deviation 1 (384 values).
constexpr int kMouthDescriptorDimension = 540 + 384;

// Names the crop geometry and descriptor layout, so caches and models made with another
// layout are recognised. A constant string.
const char* mouth_appearance_layout();

// The affine map from image pixels to crop pixels of mouth_patch for these landmarks.
// Throws InvalidArgument on non-finite landmarks, coinciding eyes or a mouth on the eye line.
cv::Matx23d mouth_crop_transform(const Landmarks& landmarks);

// The aligned grey crop (kMouthPatchHeight x kMouthPatchWidth, CV_8U) of `image` (8-bit,
// 1, 3 (BGR) or 4 (BGRA) channels) for a face with these landmarks. Only the pixels around
// the mouth are read (large photos are shrunk there first, so the crop does not alias);
// outside the image the border is replicated. Throws InvalidArgument on an empty or not
// 8-bit image, non-finite landmarks, coinciding eyes, a mouth on the eye line, or a mouth
// window wholly outside the image.
cv::Mat mouth_patch(const cv::Mat& image, const Landmarks& landmarks);

// The descriptor of a crop from mouth_patch (kMouthDescriptorDimension values, all finite:
// a flat crop gives zeros). Throws InvalidArgument on a crop of another size or type.
Vector mouth_descriptor(const cv::Mat& patch);

}  // namespace emotune
