// emotune_core at the paper's problem size (Chan et al. 2019, Tables 3-4): 1,360
// motions per action, half for training (680), four emotion classes of equal size,
// 50 % of the training pairs, motion vectors of 520 (PCA 40 x 13 keyframes), 1,040
// (PCA 80) and 2,574 (no PCA) values. Synthetic data shaped like that. One thread.
#include <benchmark/benchmark.h>
#include <sys/resource.h>

#include <Eigen/Core>
#include <random>

#include "emotune/core/pairs.h"
#include "emotune/core/pca.h"
#include "emotune/core/rank_svm.h"
#include "emotune/core/strength_regressor.h"

namespace {

using emotune::Matrix;
using emotune::Vector;

constexpr int kTrainSamples = 680;
constexpr int kClasses = 4;
constexpr int kKeyframes = 13;

// Peak resident memory of the process so far, in MiB (Linux reports KiB).
double peak_rss_mib() {
  rusage usage{};
  getrusage(RUSAGE_SELF, &usage);
  return static_cast<double>(usage.ru_maxrss) / 1024.0;
}

struct TrainingSet {
  Matrix X;                // 680 x d
  std::vector<int> level;  // 0..3, 170 samples each
};

// Class-dependent means (a shared emotion direction scaled by the level plus a random
// offset per class) and correlated noise of a few latent factors plus white noise.
TrainingSet make_training_set(int d, std::uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::normal_distribution<double> normal(0.0, 1.0);
  auto random_matrix = [&](int rows, int cols) {
    Matrix m(rows, cols);
    for (Eigen::Index i = 0; i < m.size(); ++i) m.data()[i] = normal(rng);
    return m;
  };
  const Matrix direction = random_matrix(1, d), offsets = random_matrix(kClasses, d) * 0.5;
  const Matrix mixing = random_matrix(10, d), latent = random_matrix(kTrainSamples, 10);
  TrainingSet set;
  set.X = latent * mixing + random_matrix(kTrainSamples, d);
  set.level.resize(kTrainSamples);
  for (int i = 0; i < kTrainSamples; ++i) {
    set.level[i] = i % kClasses;
    set.X.row(i) += set.level[i] * 0.3 * direction + offsets.row(set.level[i]);
  }
  return set;
}

emotune::PairSet half_of_the_pairs(const std::vector<int>& level) {
  emotune::PairSampling sampling;
  sampling.fraction = 0.5;
  sampling.seed = 1;
  return emotune::pairs_from_classes(level, sampling);
}

void BM_RankSvmTrain(benchmark::State& state) {
  const int d = static_cast<int>(state.range(0));
  const TrainingSet set = make_training_set(d, 1);
  const emotune::PairSet pairs = half_of_the_pairs(set.level);
  emotune::RankSvmReport report;
  for (auto _ : state) {
    const emotune::LinearRanker ranker = emotune::RankSvmTrainer{}.train(set.X, pairs, &report);
    benchmark::DoNotOptimize(ranker.weights.data());
  }
  state.counters["pairs"] = static_cast<double>(pairs.size());
  state.counters["newton_steps"] = report.iterations;
  state.counters["cg_steps"] = report.cg_iterations;
  state.counters["objective"] = report.objective.back();
  state.counters["peak_rss_MiB"] = peak_rss_mib();
}
BENCHMARK(BM_RankSvmTrain)->Arg(520)->Arg(1040)->Arg(2574)->Unit(benchmark::kMillisecond);

void BM_PairsFromClasses(benchmark::State& state) {
  const TrainingSet set = make_training_set(8, 2);
  for (auto _ : state) benchmark::DoNotOptimize(half_of_the_pairs(set.level).ordered.data());
  state.counters["peak_rss_MiB"] = peak_rss_mib();
}
BENCHMARK(BM_PairsFromClasses)->Unit(benchmark::kMillisecond);

// The paper's regressor: strength -> 520-value motion vector, 10 tanh hidden units.
void BM_MlpRegressorTrain(benchmark::State& state) {
  const int D = static_cast<int>(state.range(0));
  const TrainingSet set = make_training_set(D, 3);
  // Strengths from a ranker-like score: level plus spread, so the map is smooth but noisy.
  std::mt19937_64 rng(4);
  std::normal_distribution<double> normal(0.0, 0.3);
  Vector s(kTrainSamples);
  for (int i = 0; i < kTrainSamples; ++i) s[i] = set.level[i] + normal(rng);
  emotune::RegressorReport report;
  for (auto _ : state) {
    const emotune::StrengthRegressor g = emotune::MlpRegressorTrainer{}.train(s, set.X, &report);
    benchmark::DoNotOptimize(g.W2.data());
  }
  state.counters["lm_steps"] = report.iterations;
  state.counters["peak_rss_MiB"] = peak_rss_mib();
}
BENCHMARK(BM_MlpRegressorTrain)->Arg(520)->Unit(benchmark::kMillisecond);

// PCA over keyframe features (680 motions x 13 keyframes, 198 values each) to 40 or
// 80 components, as the motion pipeline does before the ranker.
void BM_PcaFitKeyframes(benchmark::State& state) {
  const int k = static_cast<int>(state.range(0));
  const Matrix X = make_training_set(198, 5).X.replicate(kKeyframes, 1);
  Matrix noisy = X + 0.1 * Matrix::Random(X.rows(), X.cols());
  for (auto _ : state) {
    const emotune::Pca pca = emotune::PcaTrainer{k}.train(noisy);
    benchmark::DoNotOptimize(pca.components.data());
  }
  state.counters["rows"] = static_cast<double>(noisy.rows());
  state.counters["peak_rss_MiB"] = peak_rss_mib();
}
BENCHMARK(BM_PcaFitKeyframes)->Arg(40)->Arg(80)->Unit(benchmark::kMillisecond);

// PCA on whole motion vectors (n = 680 < d = 2574: the Gram-matrix path).
void BM_PcaFitMotionVectors(benchmark::State& state) {
  const Matrix X = make_training_set(2574, 6).X;
  for (auto _ : state) {
    const emotune::Pca pca = emotune::PcaTrainer{40}.train(X);
    benchmark::DoNotOptimize(pca.components.data());
  }
  state.counters["peak_rss_MiB"] = peak_rss_mib();
}
BENCHMARK(BM_PcaFitMotionVectors)->Unit(benchmark::kMillisecond);

}  // namespace

int main(int argc, char** argv) {
  Eigen::setNbThreads(1);  // the paper's figures are single-threaded
  benchmark::Initialize(&argc, argv);
  if (benchmark::ReportUnrecognizedArguments(argc, argv)) return 1;
  benchmark::AddCustomContext("eigen_threads", std::to_string(Eigen::nbThreads()));
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  return 0;
}
