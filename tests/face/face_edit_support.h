#pragma once
// Shared by the face-editing tests: the sample photo, its landmarks (a fixture), and a
// synthetic smile displacement for testing the warp and FaceEditor without a trained model.
#include <cmath>
#include <fstream>
#include <sstream>
#include <string>


#include "emotune/face/face_features.h"
#include "emotune/face/face_training.h"
#include "emotune/face/landmark_detector.h"
#include "../photo_support.h"
#include "../test_support.h"

namespace emotune::test {

inline cv::Mat astronaut_image() {
  return read_pixels(shipped("samples/astronaut.png").string());
}

// dlib's 68 landmarks of astronaut.png, stored in tests/data/face_edit.
inline Landmarks astronaut_landmarks() {
  std::ifstream in(fixture("face_edit/astronaut_landmarks.txt"));
  Landmarks landmarks{};
  std::string line;
  std::size_t i = 0;
  while (std::getline(in, line) && i < landmarks.size()) {
    if (line.empty() || line[0] == '#') continue;
    std::istringstream(line) >> landmarks[i].x >> landmarks[i].y;
    ++i;
  }
  return landmarks;
}

// A smile-like change of `amount` (about 0.1 eye distances at the mouth corners per unit):
// corners out and up, lips part, lower lids rise. Negative amounts frown; with
// `frown_opens` they also drop the lower lip (0.06 eye distances per unit), as LFW's least
// happy faces, many of them talking, teach the real model: a narrowing, opening "o".
inline Landmarks synthetic_smile(const Landmarks& detected, double amount, bool frown_opens = false) {
  Landmarks moved = detected;
  const float e = static_cast<float>(face_frame(detected).scale * amount);
  auto move = [&](int i, float dx, float dy) { moved[i] += cv::Point2f(dx * e, dy * e); };
  move(48, -0.06f, -0.08f);
  move(54, 0.06f, -0.08f);
  move(49, -0.03f, -0.04f);
  move(53, 0.03f, -0.04f);
  move(59, -0.03f, -0.02f);
  move(55, 0.03f, -0.02f);
  for (int i : {56, 57, 58, 65, 66, 67}) move(i, 0, 0.03f);
  if (frown_opens && amount < 0)
    for (int i : {56, 57, 58, 65, 66, 67}) move(i, 0, -0.09f);
  for (int i : {40, 41, 46, 47}) move(i, 0, -0.02f);
  return moved;
}

// A one-cluster happiness model trained on 80 synthetic smiles of the astronaut's face
// (amount uniform in [-1.5, 1.5], labels = amount, small landmark jitter): a real
// FaceModel, so the editor and the command line can be tested without the LFW data.
inline FaceModel synthetic_smile_model(bool frown_opens = false) {
  const Landmarks base = astronaut_landmarks();
  cv::RNG rng(3);
  FaceDataset data;
  const int n = 80;
  data.features.resize(n, kFaceFeatureDimension);
  data.poses.resize(n, kPoseFeatureDimension);
  for (int i = 0; i < n; ++i) {
    const double amount = rng.uniform(-1.5, 1.5);
    Landmarks face = synthetic_smile(base, amount, frown_opens);
    for (auto& p : face) {
      const double dy = rng.gaussian(0.3), dx = rng.gaussian(0.3);  // sequenced: one order on every compiler
      p += cv::Point2f(static_cast<float>(dx), static_cast<float>(dy));
    }
    data.files.push_back("synthetic/" + std::to_string(i) + ".png");
    data.persons.push_back("synthetic");
    data.features.row(i) = face_features(face).transpose();
    data.poses.row(i) = pose_features(face).transpose();
    data.attribute.push_back(amount);
    data.expression.push_back(-1);
  }
  FaceModelTrainer trainer;
  trainer.clustering.clusters = 1;
  trainer.appearance_components = 0;  // synthetic landmarks have no pixels
  trainer.ordered_threshold = 0.3;
  return trainer.train(data);
}

}  // namespace emotune::test
