#pragma once
// The AVX2 build of dlib's frontal detector, behind plain functions (frontal_detector.h
// says when it runs). Its dlib types live only in frontal_detector_avx2.cpp.
#include <string>
#include <vector>

#include <opencv2/core.hpp>

#include "emotune/face/frontal_detector.h"

namespace emotune::avx2 {

struct Detector;

// A detector read from the bytes of dlib::serialize(frontal_face_detector).
Detector* new_detector(const std::string& serialized);
Detector* copy_detector(const Detector& detector);
void delete_detector(Detector* detector);

// As FrontalDetector::operator(); `grey` is CV_8UC1. Call only where cpu_supports_avx2().
std::vector<FrontalDetection> detect(Detector& detector, const cv::Mat& grey);

}  // namespace emotune::avx2
