// Uses each installed library: trains a ranker (core), reads the installed face model
// (face) and lists the installed motion models (motion). Prints one line per library.
#include <cstdio>

#include "emotune/core/rank_svm.h"
#include "emotune/core/resources.h"
#include "emotune/face/face_model.h"
#include "emotune/motion/motion_library.h"

int main() {
  emotune::Matrix x(2, 1);
  x << 1.0, 0.0;
  emotune::PairSet pairs;
  pairs.ordered.push_back({0, 1});
  const emotune::LinearRanker ranker = emotune::RankSvmTrainer().train(x, pairs);
  std::printf("core: ranker weight %.3f\n", ranker.weights(0));
  const emotune::FaceModel face = emotune::load_face_model(emotune::default_face_model_path());
  std::printf("face: model of %d pose clusters\n", face.clusters.size());
  const auto motion = emotune::motion::MotionLibrary::load(emotune::motion::MotionLibrary::default_directory());
  std::printf("motion: %d models in %s\n", static_cast<int>(motion.models().size()),
              emotune::resources_dir().string().c_str());
  return ranker.weights(0) > 0 && face.clusters.size() > 0 && !motion.models().empty() ? 0 : 1;
}
