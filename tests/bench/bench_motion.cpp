// Motion speed: reading, synthesis of one motion, training (rankers per PCA setting as in
// the paper's Table 3, regressors as in Table 4, all shipped models). The data-set
// benchmarks run only where ../shared/data/mocap (or $EMOTUNE_DATA/mocap) exists.
#include <benchmark/benchmark.h>

#include <algorithm>
#include <cstdlib>
#include <filesystem>
#include <numeric>

#include "emotune/core/resources.h"
#include "emotune/core/strength_regressor.h"
#include "emotune/motion/motion_library.h"
#include "emotune/motion/motion_training.h"
#include "motion/synthetic_motion.h"

namespace fs = std::filesystem;
using namespace emotune::motion;

namespace {

fs::path mocap_dir() {
  if (const char* env = std::getenv("EMOTUNE_DATA"); env && fs::is_directory(fs::path(env) / "mocap"))
    return fs::path(env) / "mocap";
  const fs::path beside = fs::path(EMOTUNE_SOURCE_DIR).parent_path() / "shared/data/mocap";
  return fs::is_directory(beside) ? beside : fs::path();
}

void BM_ReadBvh(benchmark::State& state) {
  const std::string path = std::string(EMOTUNE_TEST_DATA_DIR) + "/motion/walk_cut.bvh";
  for (auto _ : state) benchmark::DoNotOptimize(load_motion(path));
}
BENCHMARK(BM_ReadBvh)->Unit(benchmark::kMicrosecond);

void BM_SynthesizeShipped(benchmark::State& state, std::string action, std::string emotion) {
  const MotionLibrary library = MotionLibrary::load(emotune::shipped_resource("motion", nullptr).string());
  const MotionModel& model = library.model(action, emotion);
  // Every strength a user may ask for, -0.5 .. 1.5 in steps of 0.1.
  int step = 0;
  for (auto _ : state) {
    benchmark::DoNotOptimize(model.synthesize(std::min(kMinStrength + 0.1 * step, kMaxStrength)));
    step = (step + 1) % 21;
  }
}

void BM_TrainAllShipped(benchmark::State& state) {
  const fs::path mocap = mocap_dir();
  for (auto _ : state) {
    int models = 0;
    for (const char* set : {"bandai1", "bandai2-energy"}) {
      std::vector<LoadFailure> failures;
      const auto takes = load_takes({(mocap / set).string()}, 0, &failures);
      models += static_cast<int>(train_motion_models(takes, MotionModelTrainer{}).models.size());
    }
    state.counters["models"] = models;
  }
}

// Tables 3-4 setting: one bandai2-energy action, half of its 60 takes, all pairs.
struct ActionData {
  std::vector<Take> takes;
  std::vector<Matrix> features;
  std::vector<int> train;
};

const ActionData& walk_half() {
  static const ActionData data = [] {
    ActionData d;
    std::vector<LoadFailure> failures;
    for (auto& t : load_takes({(mocap_dir() / "bandai2-energy").string()}, 0, &failures))
      if (t.action == "walk") d.takes.push_back(std::move(t));
    d.features = MotionModelTrainer{}.features(d.takes);
    for (int i = 0; i < static_cast<int>(d.takes.size()); i += 2) d.train.push_back(i);
    return d;
  }();
  return data;
}

void BM_TrainRanker(benchmark::State& state, int components, RankerInput input) {
  const ActionData& d = walk_half();
  MotionModelTrainer trainer;
  trainer.pca_components = components;
  trainer.ranker_input = input;
  const EmotionScale& energy = *find_emotion_scale("energy");
  std::vector<int> levels;
  for (int i : d.train) levels.push_back(energy.level(d.takes[i].style));
  for (auto _ : state) {
    const emotune::Pca pca = trainer.fit_pca(d.features, d.train);
    const Matrix X = trainer.ranking_vectors(d.takes, d.features, d.train, components > 0 ? &pca : nullptr);
    benchmark::DoNotOptimize(trainer.train_ranker(X, levels));
    state.counters["dimension"] = static_cast<double>(X.cols());
  }
}

void BM_TrainRegressor(benchmark::State& state, int components) {
  const ActionData& d = walk_half();
  MotionModelTrainer trainer;
  trainer.pca_components = components;
  const emotune::Pca pca = trainer.fit_pca(d.features, d.train);
  const Matrix Y = trainer.motion_vectors(d.features, d.train, components > 0 ? &pca : nullptr);
  Vector s(Y.rows());
  for (Eigen::Index i = 0; i < s.size(); ++i) s[i] = find_emotion_scale("energy")->level(d.takes[d.train[i]].style) - 1.0;
  for (auto _ : state) {
    benchmark::DoNotOptimize(emotune::train_strength_regressor(s, Y, trainer.regressor, trainer.min_samples_for_mlp));
    state.counters["outputs"] = static_cast<double>(Y.cols());
  }
}

}  // namespace

int main(int argc, char** argv) {
  if (fs::exists(emotune::shipped_resource("motion/energy_walk.yml", nullptr))) {
    benchmark::RegisterBenchmark("BM_Synthesize/energy_walk", BM_SynthesizeShipped, "walk", "energy")
        ->Unit(benchmark::kMicrosecond);
    benchmark::RegisterBenchmark("BM_Synthesize/anger_run", BM_SynthesizeShipped, "run", "anger")
        ->Unit(benchmark::kMicrosecond);
    // The longest shipped motion (8.5 s at strength 1), timed by the mean wrist speed.
    benchmark::RegisterBenchmark("BM_Synthesize/anger_walk-back", BM_SynthesizeShipped, "walk-back", "anger")
        ->Unit(benchmark::kMicrosecond);
    // With the detail at gain 1 (the energy walk's is 0.5): one more pass over the frames.
    benchmark::RegisterBenchmark("BM_Synthesize/energy_wave", BM_SynthesizeShipped, "wave-both-hands", "energy")
        ->Unit(benchmark::kMicrosecond);
  }
  if (!mocap_dir().empty()) {
    benchmark::RegisterBenchmark("BM_TrainAllShipped", BM_TrainAllShipped)->Unit(benchmark::kSecond)->Iterations(1);
    for (int c : {40, 80, 0}) {
      const std::string name = c ? "PCA" + std::to_string(c) : "noPCA";
      benchmark::RegisterBenchmark(("BM_TrainRanker/motion_vector/" + name).c_str(), BM_TrainRanker, c,
                                   RankerInput::MotionVector)
          ->Unit(benchmark::kMillisecond);
      benchmark::RegisterBenchmark(("BM_TrainRegressor/" + name).c_str(), BM_TrainRegressor, c)
          ->Unit(benchmark::kMillisecond);
    }
    benchmark::RegisterBenchmark("BM_TrainRanker/statistics", BM_TrainRanker, 40, RankerInput::Statistics)
        ->Unit(benchmark::kMillisecond);
  }
  benchmark::Initialize(&argc, argv);
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  return 0;
}
