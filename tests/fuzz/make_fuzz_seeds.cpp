// Writes small valid model files into the folder given, the seeds of the model fuzzers:
// face models (one geometry-only cluster with a linear regressor; two clusters with MLP
// regressors, an appearance part and a mouth texture) and motion models trained on the
// test suites' synthetic walks (with and without PCA, registered poses, detail), each as
// YAML and JSON. Values are mostly whole numbers: the files stay short.
//   make_fuzz_seeds FACE_DIR MOTION_DIR
#include <cmath>
#include <cstdio>
#include <stdexcept>
#include <string>
#include <vector>

#include "emotune/face/face_model.h"
#include "emotune/face/mouth_appearance.h"
#include "emotune/face/mouth_texture.h"
#include "emotune/motion/motion_model_io.h"
#include "emotune/motion/motion_dataset.h"
#include "emotune/motion/motion_training.h"
#include "mean_face.h"
#include "synthetic_motion.h"

namespace {

using emotune::Matrix;
using emotune::Vector;

emotune::StrengthRegressor regressor(int outputs, int hidden) {
  emotune::StrengthRegressor g;
  g.kind = hidden > 0 ? emotune::StrengthRegressor::Kind::Mlp : emotune::StrengthRegressor::Kind::Linear;
  g.s_min = -2, g.s_max = 2;
  g.output_mean = Vector::Zero(outputs);
  g.output_std = Vector::Ones(outputs);
  g.W1 = Vector::Ones(hidden);
  g.b1 = Vector::Zero(hidden);
  g.W2 = Matrix::Zero(outputs, hidden > 0 ? hidden : 1);
  for (int i = 0; i < outputs; i += 7) g.W2(i, 0) = 1;  // a few points move
  g.b2 = Vector::Zero(outputs);
  return g;
}

emotune::FaceModel face_model(int clusters, int hidden, int appearance_components, bool texture) {
  emotune::FaceModel m;
  m.attribute = "happiness";
  m.clusters.centroids = Matrix::Zero(clusters, emotune::kPoseFeatureDimension);
  for (int k = 0; k < clusters; ++k) m.clusters.centroids(k, k) = 1;
  if (appearance_components > 0) {
    emotune::Pca& p = m.appearance;
    p.mean = Vector::Zero(emotune::kMouthDescriptorDimension);
    p.components = Matrix::Identity(emotune::kMouthDescriptorDimension, appearance_components);
    p.explained_variance = Vector::Ones(appearance_components);
    p.total_variance = appearance_components;
  }
  for (int k = 0; k < clusters; ++k) {
    emotune::FaceClusterModel c;
    c.training_faces = 10;
    c.ranker.weights = Vector::Zero(emotune::kFaceFeatureDimension + appearance_components);
    c.ranker.weights(k) = 1;
    c.regressor = regressor(emotune::kFaceFeatureDimension, hidden);
    m.models.push_back(c);
  }
  if (texture) {
    for (const cv::Point2f& p : emotune::texture_points(emotune::fuzz::mean_face()))
      m.texture.mean_shape.emplace_back(std::round(p.x), std::round(p.y));
    m.texture.change = cv::Mat::zeros(emotune::kMouthPatchHeight, emotune::kMouthPatchWidth, CV_32F);
    m.texture.change(cv::Rect(20, 12, 8, 8)) = 1;
  }
  return m;
}

std::vector<emotune::motion::Take> synthetic_takes() {
  static const char* styles[] = {"exhausted", "normal", "active"};
  std::vector<emotune::motion::Take> takes;
  for (int level = 0; level < 3; ++level)
    for (int i = 0; i < 4; ++i) {
      const auto bvh = emotune::test::synthetic_walk(level, 10 * level + i, 40 + 4 * i);
      takes.push_back(emotune::motion::make_take("walk" + std::to_string(level) + "_" + std::to_string(i),
                                                 {"walk", styles[level]}, emotune::motion::motion_from_bvh(bvh),
                                                 emotune::motion::rotation_channel_statistics(bvh.skeleton, bvh.channels)));
    }
  return takes;
}

emotune::motion::MotionModel motion_model(const std::vector<emotune::motion::Take>& takes, int pca, bool registered) {
  emotune::motion::MotionModelTrainer trainer;
  trainer.keyframes = 4;
  trainer.pca_components = pca;
  trainer.detail_donors_per_class = 1;
  trainer.detail_gains = {1.0};
  if (registered) trainer.keyframe_choice = emotune::motion::MotionModelTrainer::KeyframeChoice::RegisteredPoses;
  const auto result = emotune::motion::train_motion_models(takes, trainer);
  if (result.models.empty()) throw std::runtime_error("make_fuzz_seeds: no motion model trained");
  return result.models.front();
}

}  // namespace

int main(int argc, char** argv) {
  if (argc != 3) {
    std::fprintf(stderr, "usage: make_fuzz_seeds FACE_DIR MOTION_DIR\n");
    return 2;
  }
  const std::string face = argv[1], motion = argv[2];
  for (const char* ext : {".yml", ".json"}) {
    emotune::save_face_model(face + "/linear" + ext, face_model(1, 0, 0, false));
    emotune::save_face_model(face + "/appearance_texture" + ext, face_model(2, 2, 2, true));
  }
  const auto takes = synthetic_takes();
  const auto with_pca = motion_model(takes, 3, false), registered = motion_model(takes, 0, true);
  for (const char* ext : {".yml", ".json"}) {
    emotune::motion::save_motion_model(motion + "/pca" + ext, with_pca);
    emotune::motion::save_motion_model(motion + "/registered_poses" + ext, registered);
  }
  return 0;
}
