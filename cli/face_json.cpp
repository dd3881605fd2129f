#include "face_json.h"

#include <cmath>

namespace emotune::cli {

namespace {
double tenths(double v) { return std::round(v * 10.0) / 10.0; }
}  // namespace

nlohmann::json box_json(const cv::Rect& box) { return {box.x, box.y, box.width, box.height}; }

nlohmann::json landmarks_json(const Landmarks& landmarks) {
  nlohmann::json points = nlohmann::json::array();
  for (const auto& p : landmarks) points.push_back({tenths(p.x), tenths(p.y)});
  return points;
}

nlohmann::json face_json(const DetectedFace& face, const FaceScore& score, const std::string& strength_key) {
  return {{"box", box_json(face.box)},
          {"cluster", score.cluster},
          {strength_key, std::round(score.strength * 1000.0) / 1000.0},
          {"landmarks", landmarks_json(face.landmarks)}};
}

}  // namespace emotune::cli
