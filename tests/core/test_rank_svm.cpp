#include "emotune/core/rank_svm.h"

#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <string>

#include "emotune/core/metrics.h"
#include "synthetic.h"

namespace emotune {
namespace {

using testing::LinearAttributeData;
using testing::make_linear_attribute_data;
using testing::to_std;

// Gradient of the RankSVM objective at w, written out independently of the trainer.
Vector objective_gradient(const Matrix& X, const PairSet& pairs, double C, const Vector& w) {
  const Vector f = X * w;
  Vector g = Vector::Zero(X.rows());
  for (const auto& p : pairs.ordered) {
    const double slack = 1.0 - (f[p.higher] - f[p.lower]);
    if (slack > 0) {
      g[p.higher] -= slack;
      g[p.lower] += slack;
    }
  }
  for (const auto& p : pairs.similar) {
    const double gap = f[p.higher] - f[p.lower];
    g[p.higher] += gap;
    g[p.lower] -= gap;
  }
  return w + 2.0 * C * X.transpose() * g;
}

void expect_monotone(const RankSvmReport& report) {
  ASSERT_GE(report.objective.size(), 2u);
  for (std::size_t i = 1; i < report.objective.size(); ++i)
    EXPECT_LE(report.objective[i], report.objective[i - 1]) << "objective rose at step " << i;
}

// Train on the first half of the samples, return the held-out accuracy on the second half.
double held_out_accuracy(const LinearAttributeData& data, double t_ordered, double t_similar,
                         bool include_similar, RankSvmReport* report = nullptr) {
  const int n = static_cast<int>(data.X.rows()), half = n / 2;
  PairSampling sampling;
  sampling.include_similar = include_similar;
  const std::vector<double> strength = to_std(data.strength);
  const PairSet train =
      pairs_from_scores(std::vector<double>(strength.begin(), strength.begin() + half), t_ordered, t_similar, sampling);
  const LinearRanker ranker = RankSvmTrainer{}.train(data.X.topRows(half), train, report);
  const PairSet test = pairs_from_scores(std::vector<double>(strength.begin() + half, strength.end()), t_ordered, 0.0);
  return pairwise_accuracy(ranker.score(Matrix(data.X.bottomRows(n - half))), test.ordered);
}

TEST(RankSvm, RecoversAKnownWeightVector) {
  const auto data = make_linear_attribute_data(600, 20, 4, 11);
  const double sigma = std::sqrt(data.true_weights.squaredNorm());  // std of the strength
  RankSvmReport report;
  const double accuracy = held_out_accuracy(data, 0.25 * sigma, 0.02 * sigma, true, &report);
  EXPECT_GE(accuracy, 0.99);
  EXPECT_TRUE(report.converged);
  expect_monotone(report);
}

TEST(RankSvm, RecoversAKnownWeightVectorWithMoreFeaturesThanSamples) {
  // d > n takes the Gram-matrix path. Features are 400 noisy mixtures of 8 latent
  // factors (like PCA-free motion vectors), the strength a linear function of them.
  const int n = 400, d = 400, latent = 8;
  const auto factors = make_linear_attribute_data(n, latent, 4, 12);
  std::mt19937_64 rng(99);
  std::normal_distribution<double> normal(0.0, 1.0);
  Matrix mixing(latent, d), noise(n, d);
  for (Eigen::Index i = 0; i < mixing.size(); ++i) mixing.data()[i] = normal(rng);
  for (Eigen::Index i = 0; i < noise.size(); ++i) noise.data()[i] = 0.05 * normal(rng);
  LinearAttributeData data = factors;
  data.X = factors.X * mixing + noise;
  const double sigma = std::sqrt(factors.true_weights.squaredNorm());
  RankSvmReport report;
  const double accuracy = held_out_accuracy(data, 0.25 * sigma, 0.02 * sigma, true, &report);
  EXPECT_GE(accuracy, 0.99);
  EXPECT_TRUE(report.converged);
  expect_monotone(report);
}

constexpr RankSvmTrainer::Solver kSolvers[] = {RankSvmTrainer::Solver::Exact,
                                               RankSvmTrainer::Solver::ConjugateGradients};

TEST(RankSvm, SolutionIsStationaryOnEveryPath) {
  // d < n: primal factorization; d > n: Gram-matrix factorization; and CG for both.
  for (const int d : {15, 300})
    for (const auto solver : kSolvers) {
      const auto data = make_linear_attribute_data(120, d, 4, 13);
      const PairSet pairs = pairs_from_classes(data.level);
      RankSvmTrainer trainer;
      trainer.tolerance = 1e-14;
      trainer.solver = solver;
      RankSvmReport report;
      const LinearRanker ranker = trainer.train(data.X, pairs, &report);
      const std::string where = "d = " + std::to_string(d) + ", solver " + std::to_string(static_cast<int>(solver));
      EXPECT_TRUE(report.converged) << where;
      const Vector gradient = objective_gradient(data.X, pairs, trainer.C, ranker.weights);
      EXPECT_LT(gradient.norm(), 1e-6 * (1.0 + ranker.weights.norm())) << where;
      expect_monotone(report);
    }
}

TEST(RankSvm, SolversAgree) {
  const auto data = make_linear_attribute_data(200, 60, 4, 19);
  PairSampling half;
  half.fraction = 0.5;
  const PairSet pairs = pairs_from_classes(data.level, half);
  RankSvmTrainer exact, iterative;
  exact.solver = RankSvmTrainer::Solver::Exact;
  iterative.solver = RankSvmTrainer::Solver::ConjugateGradients;
  RankSvmReport exact_report, iterative_report;
  const Vector a = exact.train(data.X, pairs, &exact_report).weights;
  const Vector b = iterative.train(data.X, pairs, &iterative_report).weights;
  EXPECT_LT((a - b).norm(), 1e-5 * a.norm());
  EXPECT_NEAR(exact_report.objective.back(), iterative_report.objective.back(), 1e-8 * exact_report.objective.back());
  EXPECT_GT(iterative_report.cg_iterations, 0);
  EXPECT_EQ(exact_report.cg_iterations, 0);
}

TEST(RankSvm, SimilarPairsShrinkScoreSpreadWithinAClass) {
  // Four classes. Feature 0 separates them widely but varies within a class; feature 1
  // separates them narrowly and precisely. The large margin alone prefers feature 0
  // (small weights); similar pairs ask for equal scores within a class, i.e. feature 1.
  const int n = 400, d = 10, classes = 4;
  std::mt19937_64 rng(14);
  std::normal_distribution<double> normal(0.0, 1.0);
  Matrix X(n, d);
  std::vector<int> level(n);
  for (int i = 0; i < n; ++i) {
    level[i] = i % classes;
    for (int j = 0; j < d; ++j) X(i, j) = normal(rng);
    X(i, 0) = 10.0 * level[i] + 2.0 * normal(rng);
    X(i, 1) = 1.0 * level[i] + 0.05 * normal(rng);
  }
  // Within-class sum of squares of the scores over their total sum of squares.
  auto within_share = [&](const Vector& scores) {
    double within = 0.0;
    for (int c = 0; c < classes; ++c) {
      double sum = 0.0, sum_sq = 0.0, count = 0.0;
      for (int i = 0; i < n; ++i)
        if (level[i] == c) {
          sum += scores[i];
          sum_sq += scores[i] * scores[i];
          count += 1;
        }
      within += sum_sq - sum * sum / count;
    }
    return within / (scores.array() - scores.mean()).square().sum();
  };
  PairSampling ordered_only;
  ordered_only.include_similar = false;
  const LinearRanker without = RankSvmTrainer{}.train(X, pairs_from_classes(level, ordered_only));
  const LinearRanker with = RankSvmTrainer{}.train(X, pairs_from_classes(level));
  const double share_without = within_share(without.score(X));
  const double share_with = within_share(with.score(X));
  EXPECT_LT(share_with, 0.5 * share_without) << "without " << share_without << ", with " << share_with;
}

TEST(RankSvm, ConvergesMonotonicallyOnIllConditionedInputs) {
  auto data = make_linear_attribute_data(300, 12, 4, 15);
  // Feature scales from 1e-4 to 1e4: a Hessian condition number near 1e16.
  for (int j = 0; j < data.X.cols(); ++j) data.X.col(j) *= std::pow(10.0, -4.0 + 8.0 * j / (data.X.cols() - 1));
  for (const auto solver : kSolvers) {
    RankSvmTrainer trainer;
    trainer.solver = solver;
    RankSvmReport report;
    const LinearRanker ranker = trainer.train(data.X, pairs_from_classes(data.level), &report);
    expect_monotone(report);
    EXPECT_TRUE(report.converged);
    EXPECT_TRUE(ranker.weights.allFinite());
    EXPECT_GT(pairwise_accuracy(ranker.score(data.X), pairs_from_classes(data.level).ordered), 0.9);
  }
}

TEST(RankSvm, ConvergesMonotonicallyWithDuplicateSamplesAndFeatures) {
  for (const int d : {10, 200}) {
    const auto base = make_linear_attribute_data(60, d, 3, 16);
    // Every sample three times and every feature twice: singular X^T X and X X^T.
    Matrix X(180, 2 * d);
    std::vector<int> level(180);
    for (int i = 0; i < 180; ++i) {
      X.row(i) << base.X.row(i % 60), base.X.row(i % 60);
      level[i] = base.level[i % 60];
    }
    for (const auto solver : kSolvers) {
      RankSvmTrainer trainer;
      trainer.solver = solver;
      RankSvmReport report;
      const LinearRanker ranker = trainer.train(X, pairs_from_classes(level), &report);
      expect_monotone(report);
      EXPECT_TRUE(report.converged) << "d = " << d;
      EXPECT_TRUE(ranker.weights.allFinite());
      // Duplicated features get equal weights (the minimum-norm symmetric solution).
      EXPECT_LT((ranker.weights.head(d) - ranker.weights.tail(d)).norm(), 1e-6 * ranker.weights.norm());
    }
  }
}

TEST(RankSvm, ScoreStatisticsDescribeTheTrainingSamples) {
  const auto data = make_linear_attribute_data(200, 8, 4, 17);
  const LinearRanker ranker = RankSvmTrainer{}.train(data.X, pairs_from_classes(data.level));
  const Vector scores = ranker.score(data.X);
  EXPECT_NEAR(ranker.score_mean, scores.mean(), 1e-9);
  EXPECT_NEAR(ranker.score_std, std::sqrt((scores.array() - scores.mean()).square().sum() / 199.0), 1e-9);
  EXPECT_NEAR(ranker.zscore(data.X.row(0).transpose()), (scores[0] - scores.mean()) / ranker.score_std, 1e-9);
}

TEST(RankSvm, IterationCapIsHonoured) {
  const auto data = make_linear_attribute_data(200, 8, 4, 18);
  RankSvmTrainer trainer;
  trainer.max_iterations = 1;
  RankSvmReport report;
  trainer.train(data.X, pairs_from_classes(data.level), &report);
  EXPECT_EQ(report.iterations, 1);
  EXPECT_EQ(report.objective.size(), 2u);
}

TEST(RankSvm, BadInputIsRefused) {
  const Matrix X = Matrix::Random(4, 3);
  PairSet pairs;
  EXPECT_THROW(RankSvmTrainer{}.train(X, pairs), emotune::InvalidArgument);
  pairs.ordered.push_back({0, 4});
  EXPECT_THROW(RankSvmTrainer{}.train(X, pairs), emotune::InvalidArgument);
  pairs.ordered[0] = {0, 1};
  RankSvmTrainer bad_c;
  bad_c.C = 0.0;
  EXPECT_THROW(bad_c.train(X, pairs), emotune::InvalidArgument);
  Matrix with_nan = X;
  with_nan(1, 1) = std::nan("");
  EXPECT_THROW(RankSvmTrainer{}.train(with_nan, pairs), emotune::InvalidArgument);
  const LinearRanker ranker = RankSvmTrainer{}.train(X, pairs);
  EXPECT_THROW(ranker.score(Vector(Vector::Zero(2))), emotune::InvalidArgument);
  EXPECT_THROW(ranker.score(Matrix(Matrix::Zero(2, 2))), emotune::InvalidArgument);
}

}  // namespace
}  // namespace emotune
