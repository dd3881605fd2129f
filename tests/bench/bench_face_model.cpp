// Face model speed: loading the shipped model, scoring (with the mouth crop) and moving a face's landmarks,
// training from cached landmarks, and landmark detection on an LFW photo.
#include <benchmark/benchmark.h>

#include <filesystem>


#include "emotune/core/resources.h"
#include "emotune/face/face_training.h"
#include "emotune/face/lfw_dataset.h"
#include "photo_support.h"

namespace {
namespace fs = std::filesystem;
using namespace emotune;

const std::string kModel = emotune::shipped_resource("face/happiness.yml", nullptr).string();
const std::string kLfw = std::string(EMOTUNE_SOURCE_DIR) + "/../shared/data/lfw";

cv::Mat lfw_photo() {
  return emotune::test::read_bgr(std::string(EMOTUNE_TEST_DATA_DIR) + "/face/lfw/images/Pete_Sampras/Pete_Sampras_0005.jpg");
}

// The landmarks of the fixture photo (needs the dlib model).
Landmarks lfw_face() {
  static const Landmarks face = LandmarkDetector().detect(lfw_photo()).at(0).landmarks;
  return face;
}

void BM_LoadFaceModel(benchmark::State& state) {
  for (auto _ : state) benchmark::DoNotOptimize(load_face_model(kModel));
  state.counters["file_KB"] = static_cast<double>(fs::file_size(kModel)) / 1024.0;
}
BENCHMARK(BM_LoadFaceModel)->Unit(benchmark::kMillisecond);

// The canonical score: cluster, geometry and (shipped model) the mouth crop's descriptor.
void BM_ScoreFace(benchmark::State& state) {
  const FaceModel model = load_face_model(kModel);
  const cv::Mat image = lfw_photo();
  const Landmarks face = lfw_face();
  for (auto _ : state) benchmark::DoNotOptimize(model.score(image, face));
}
BENCHMARK(BM_ScoreFace)->Unit(benchmark::kMicrosecond);

void BM_MovedLandmarks(benchmark::State& state) {
  const FaceModel model = load_face_model(kModel);
  const Landmarks face = lfw_face();
  const FaceScore before = model.score(lfw_photo(), face);
  for (auto _ : state) benchmark::DoNotOptimize(model.moved_landmarks(face, before, 1.0));
}
BENCHMARK(BM_MovedLandmarks)->Unit(benchmark::kMicrosecond);

// Needs ../shared/data/lfw and a landmark cache already built by train-face (the
// default cache path); skipped otherwise.
void BM_TrainFromCache(benchmark::State& state) {
  const std::string images = kLfw + "/images";
  const std::string cache = default_landmark_cache_path(images);
  if (!fs::exists(kLfw) || !fs::exists(cache)) {
    state.SkipWithError("SKIPPED: needs ../shared/data/lfw and its landmark cache (run emotune train-face once)");
    return;
  }
  for (auto _ : state) {
    const LandmarkCache landmarks = cached_landmarks(images, list_lfw_images(kLfw), cache, LandmarkDetectorOptions{}, 0);
    const FaceDataset data = make_face_dataset(landmarks, read_kumar_attribute(kLfw + "/kumar_attributes_subset.tsv", "Smiling"),
                                               read_expressions(kLfw + "/expressions.csv"));
    benchmark::DoNotOptimize(FaceModelTrainer{}.train(data));
  }
}
BENCHMARK(BM_TrainFromCache)->Unit(benchmark::kSecond)->Iterations(1);

void BM_DetectLfwFace(benchmark::State& state) {
  const cv::Mat image = lfw_photo();
  LandmarkDetector detector;
  for (auto _ : state) benchmark::DoNotOptimize(detector.detect(image));
}
BENCHMARK(BM_DetectLfwFace)->Unit(benchmark::kMillisecond);

}  // namespace

BENCHMARK_MAIN();
