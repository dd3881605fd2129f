#pragma once
// The AVX2 build of dlib's frontal detector, behind plain functions (frontal_detector.h
// says when it runs). Its dlib types live only in frontal_detector_avx2.cpp.
#include <string>
#include <vector>

#include <opencv2/core.hpp>

#include "emotune/face/frontal_detector.h"

namespace emotune::avx2 {

struct Detector;

// dlib's detections (either build's dlib::rect_detection) as FrontalDetections.
template <class RectDetections>
std::vector<FrontalDetection> frontal_detections(const RectDetections& found) {
  std::vector<FrontalDetection> out;
  for (const auto& d : found)
    out.push_back({cv::Rect(static_cast<int>(d.rect.left()), static_cast<int>(d.rect.top()),
                            static_cast<int>(d.rect.width()), static_cast<int>(d.rect.height())),
                   d.detection_confidence});
  return out;
}

// A detector read from the bytes of dlib::serialize(frontal_face_detector).
Detector* new_detector(const std::string& serialized);
Detector* copy_detector(const Detector& detector);
void delete_detector(Detector* detector);

// As FrontalDetector::operator(); `grey` is CV_8UC1. Call only where cpu_supports_avx2().
std::vector<FrontalDetection> detect(Detector& detector, const cv::Mat& grey);
// As FrontalDetector::nearby; the same conditions.
std::vector<FrontalDetection> nearby(Detector& detector, const cv::Mat& grey, const cv::Rect& box,
                                     const NearbyScan& scan);

}  // namespace emotune::avx2
