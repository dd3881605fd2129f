#pragma once
// JSON for face results, shared by `score` and `edit` so both print faces the same way.
#include <nlohmann/json.hpp>

#include "emotune/face/face_model.h"
#include "emotune/face/landmark_detector.h"

namespace emotune::cli {

// [x, y, w, h]
nlohmann::json box_json(const cv::Rect& box);
// [[x, y], ...] (68 points, pixels, 0.1 px precision)
nlohmann::json landmarks_json(const Landmarks& landmarks);
// {"box": ..., "cluster": k, "happiness": strength, "landmarks": ...}; the strength key is
// `strength_key` (the model's attribute, "happiness" for the default model).
nlohmann::json face_json(const DetectedFace& face, const FaceScore& score,
                         const std::string& strength_key = "happiness");

}  // namespace emotune::cli
