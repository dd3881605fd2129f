#include "emotune/face/mouth_appearance.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <mutex>
#include <vector>

#include <opencv2/imgproc.hpp>
#include <opencv2/objdetect.hpp>

#include "emotune/face/face_features.h"
#include "emotune/face/ibug68.h"

namespace emotune {

namespace {
// Where the eye centres and the mouth centre go in the 96 x 96 face, relative to the crop's
// top-left corner (the crop is x 24..72, y 56..88 of that face).
const cv::Point2f kCropOrigin(24.0f, 56.0f);
const std::array<cv::Point2f, 3> kAlignedPoints = {cv::Point2f(30.0f, 36.0f) - kCropOrigin,
                                                   cv::Point2f(66.0f, 36.0f) - kCropOrigin,
                                                   cv::Point2f(48.0f, 72.0f) - kCropOrigin};
const cv::Size kGreySize(24, 16);

cv::Point2f mean_of(const Landmarks& lm, ibug68::Range range) {
  cv::Point2f sum(0, 0);
  for (int i = range.first; i <= range.last; ++i) sum += lm[static_cast<std::size_t>(i)];
  return sum / static_cast<float>(range.size());
}

cv::Point2d apply(const cv::Matx23d& a, const cv::Point2d& p) {
  return {a(0, 0) * p.x + a(0, 1) * p.y + a(0, 2), a(1, 0) * p.x + a(1, 1) * p.y + a(1, 2)};
}
}  // namespace

const char* mouth_appearance_layout() {
  return "mouth 48x32 (eyes 36 px apart, mouth 36 px below); HOG 8px cells 16px blocks 9 bins + grey 24x16";
}

cv::Matx23d mouth_crop_transform(const Landmarks& landmarks) {
  face_frame(landmarks);  // the same checks as the geometry: finite points, distinct eyes
  const std::array<cv::Point2f, 3> source = {mean_of(landmarks, ibug68::kRightEye),
                                             mean_of(landmarks, ibug68::kLeftEye),
                                             mean_of(landmarks, ibug68::kOuterLips)};
  const cv::Point2f eyes = source[1] - source[0], mouth = source[2] - source[0];
  // A real face has its mouth about one eye distance below the eye line.
  if (!(std::abs(eyes.cross(mouth)) > 0.05 * eyes.dot(eyes)))
    throw InvalidArgument("mouth_patch: the mouth lies on the eye line");
  return cv::getAffineTransform(source.data(), kAlignedPoints.data());
}

cv::Mat mouth_patch(const cv::Mat& image, const Landmarks& landmarks) {
  if (image.empty() || image.depth() != CV_8U || (image.channels() != 1 && image.channels() != 3 && image.channels() != 4))
    throw InvalidArgument("mouth_patch: expected a non-empty 8-bit image with 1, 3 or 4 channels");
  const cv::Matx23d to_crop = mouth_crop_transform(landmarks);

  // The source pixels the crop needs, plus a margin for interpolation.
  cv::Matx23d to_source;
  cv::invertAffineTransform(to_crop, to_source);
  std::vector<cv::Point2f> corners;
  for (const cv::Point2d c : {cv::Point2d(0, 0), cv::Point2d(kMouthPatchWidth, 0), cv::Point2d(0, kMouthPatchHeight),
                              cv::Point2d(kMouthPatchWidth, kMouthPatchHeight)})
    corners.push_back(apply(to_source, c));
  cv::Rect window = cv::boundingRect(corners);
  window = cv::Rect(window.x - 2, window.y - 2, window.width + 4, window.height + 4) & cv::Rect(cv::Point(), image.size());
  if (window.empty()) throw InvalidArgument("mouth_patch: the mouth is outside the image");

  cv::Mat grey;
  if (image.channels() == 1)
    grey = image(window);
  else
    cv::cvtColor(image(window), grey, image.channels() == 3 ? cv::COLOR_BGR2GRAY : cv::COLOR_BGRA2GRAY);
  // Crop pixel size in source pixels; a face much larger than the crop is shrunk by area
  // averaging first, as warpAffine alone would sample it sparsely.
  const double scale = std::sqrt(std::abs(to_crop(0, 0) * to_crop(1, 1) - to_crop(0, 1) * to_crop(1, 0)));
  double shrink = 1.0;
  if (scale < 0.5) {
    shrink = scale;
    cv::resize(grey, grey, cv::Size(), shrink, shrink, cv::INTER_AREA);
  }
  // Crop coordinates from the (shrunk) window: p_source = window.tl + p_window / shrink.
  cv::Matx23d from_window = to_crop;
  for (int r = 0; r < 2; ++r) {
    from_window(r, 2) += to_crop(r, 0) * window.x + to_crop(r, 1) * window.y;
    from_window(r, 0) /= shrink;
    from_window(r, 1) /= shrink;
  }
  cv::Mat patch;
  cv::warpAffine(grey, patch, from_window, cv::Size(kMouthPatchWidth, kMouthPatchHeight), cv::INTER_LINEAR,
                 cv::BORDER_REPLICATE);
  return patch;
}

Vector mouth_descriptor(const cv::Mat& patch) {
  if (patch.type() != CV_8UC1 || patch.cols != kMouthPatchWidth || patch.rows != kMouthPatchHeight)
    throw InvalidArgument("mouth_descriptor: expected a 48 x 32 8-bit grey crop from mouth_patch");
  const cv::HOGDescriptor hog(patch.size(), cv::Size(16, 16), cv::Size(8, 8), cv::Size(8, 8), 9);
  std::vector<float> gradients;
  {
    // OpenCV 4.6's HOGDescriptor::compute writes a static variable of libopencv_objdetect
    // even for separate descriptor objects (valgrind --tool=helgrind reports the race), so
    // calls are serialised here; a 48 x 32 crop takes microseconds.
    static std::mutex hog_mutex;
    std::lock_guard<std::mutex> lock(hog_mutex);
    hog.compute(patch, gradients);
  }
  cv::Mat small;
  cv::resize(patch, small, kGreySize, 0, 0, cv::INTER_AREA);
  cv::Scalar mean, deviation;
  cv::meanStdDev(small, mean, deviation);
  const double spread = std::max(deviation[0], 1.0);  // one grey level: a flat crop stays 0, never 0 / 0

  Vector d(kMouthDescriptorDimension);
  const int hog_size = static_cast<int>(gradients.size());
  if (hog_size + kGreySize.area() != kMouthDescriptorDimension)
    throw InvalidArgument("mouth_descriptor: unexpected HOG length " + std::to_string(hog_size));
  for (int i = 0; i < hog_size; ++i) d[i] = gradients[static_cast<std::size_t>(i)];
  for (int i = 0; i < kGreySize.area(); ++i) d[hog_size + i] = (small.at<std::uint8_t>(i) - mean[0]) / spread;
  return d;
}

}  // namespace emotune
