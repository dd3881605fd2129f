#pragma once
// Synthetic faces for the face-model tests: the mean LFW shape (fixture) with a "smile"
// (mouth corners out and up), a head turn (jaw shifted sideways) and noise; and pictures
// of such faces whose mouths show more or less teeth (a signal only the pixels carry).
#include <cmath>
#include <fstream>
#include <random>
#include <sstream>
#include <string>

#include <opencv2/imgproc.hpp>

#include "emotune/face/landmark_cache.h"
#include "emotune/face/landmark_detector.h"
#include "emotune/face/mouth_appearance.h"
#include "../test_support.h"

namespace emotune::test {

inline Landmarks mean_shape() {
  std::ifstream in(fixture("face/mean_shape_68.txt"));
  std::string line;
  Landmarks shape{};
  int i = 0;
  while (std::getline(in, line) && i < kLandmarkCount) {
    if (line.empty() || line[0] == '#') continue;
    std::istringstream(line) >> shape[i].x >> shape[i].y;
    ++i;
  }
  EXPECT_EQ(i, kLandmarkCount) << "face/mean_shape_68.txt";
  return shape;
}

// smile in [-1, 1] raises and widens the mouth corners; turn shifts the jaw sideways.
inline Landmarks synthetic_face(double smile, double turn, std::mt19937_64& rng, double noise = 0.3) {
  std::normal_distribution<float> jitter(0.0f, static_cast<float>(noise));
  Landmarks lm = mean_shape();
  const float s = static_cast<float>(smile);
  for (int corner : {48, 60}) lm[corner] += cv::Point2f(-3.0f * s, -3.0f * s);
  for (int corner : {54, 64}) lm[corner] += cv::Point2f(3.0f * s, -3.0f * s);
  for (int lip : {49, 53, 59, 55}) lm[lip] += cv::Point2f(0.0f, -1.5f * s);
  for (int i = 0; i <= 16; ++i) lm[i].x += static_cast<float>(12.0 * turn * std::sin(M_PI * i / 16.0));
  for (auto& p : lm) p += cv::Point2f(jitter(rng), jitter(rng));
  return lm;
}

// A cache of n synthetic faces "P<k>/P<k>_0001.jpg" with their smile values.
inline LandmarkCache synthetic_cache(int n, std::vector<double>& smile, std::uint64_t seed = 7) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> unit(-1.0, 1.0);
  LandmarkCache cache;
  smile.clear();
  for (int i = 0; i < n; ++i) {
    smile.push_back(unit(rng));
    const double turn = i % 3 == 0 ? -1.0 : i % 3 == 1 ? 0.0 : 1.0;
    LandmarkRecord r;
    r.found = true;
    r.faces_detected = 1;
    r.box = cv::Rect(60, 60, 130, 130);
    r.landmarks = synthetic_face(smile.back(), turn + 0.1 * unit(rng), rng);
    const std::string person = "P" + std::to_string(i);
    cache.files.push_back(person + "/" + person + "_0001.jpg");
    cache.records.push_back(r);
  }
  return cache;
}

// A 250 x 250 grey picture of the face `lm`: a lighter face (jaw hull), dark eyes and a dark
// mouth with a band of teeth inside, `teeth` in [0, 1] bright.
inline cv::Mat synthetic_face_image(const Landmarks& lm, double teeth) {
  cv::Mat image(250, 250, CV_8UC1, cv::Scalar(70));
  const auto polygon = [&](int first, int last) {
    std::vector<cv::Point> p;
    for (int i = first; i <= last; ++i) p.emplace_back(cvRound(lm[i].x), cvRound(lm[i].y));
    return p;
  };
  std::vector<cv::Point> hull;
  cv::convexHull(polygon(0, 26), hull);
  cv::fillConvexPoly(image, hull, cv::Scalar(170), cv::LINE_AA);
  cv::fillConvexPoly(image, polygon(36, 41), cv::Scalar(40), cv::LINE_AA);
  cv::fillConvexPoly(image, polygon(42, 47), cv::Scalar(40), cv::LINE_AA);
  cv::fillConvexPoly(image, polygon(48, 59), cv::Scalar(60), cv::LINE_AA);
  const cv::Point2f centre = (lm[48] + lm[54]) * 0.5f;
  const float width = 0.35f * static_cast<float>(cv::norm(lm[54] - lm[48]));
  cv::ellipse(image, cv::RotatedRect(centre, cv::Size2f(2 * width, 0.5f * width), 0.0f),
              cv::Scalar(60 + 180 * teeth), cv::FILLED, cv::LINE_AA);
  return image;
}

// A cache of n pictured faces with no smile in their landmarks: label[i] (in [0, 1]) is
// only how much teeth face i shows. Each record has its mouth crop.
inline LandmarkCache teeth_cache(int n, std::vector<double>& label, std::uint64_t seed = 7) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  LandmarkCache cache;
  label.clear();
  for (int i = 0; i < n; ++i) {
    label.push_back(unit(rng));
    LandmarkRecord r;
    r.found = true;
    r.faces_detected = 1;
    r.box = cv::Rect(60, 60, 130, 130);
    r.landmarks = synthetic_face(0.0, (i % 3) - 1.0, rng);
    r.mouth_patch = mouth_patch(synthetic_face_image(r.landmarks, label.back()), r.landmarks);
    const std::string person = "T" + std::to_string(i);
    cache.files.push_back(person + "/" + person + "_0001.jpg");
    cache.records.push_back(r);
  }
  return cache;
}

}  // namespace emotune::test
