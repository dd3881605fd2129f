// Cross-check against dlib's svm_rank_trainer on ordered-pairs-only problems (dlib
// solves the hinge-loss RankSVM with a cutting-plane method; ours is the squared hinge
// by Newton): held-out pair accuracy must agree within one percentage point.
#include <dlib/svm.h>
#include <gtest/gtest.h>

#include <random>

#include "emotune/core/metrics.h"
#include "emotune/core/rank_svm.h"

namespace emotune {
namespace {

using DlibSample = dlib::matrix<double, 0, 1>;

struct Problem {
  Matrix X_train, X_test;
  std::vector<int> level_train, level_test;
};

// Class levels are quartiles of a noisy linear strength, so no ranker is perfect.
Problem make_problem(int n, int d, double label_noise, std::uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::normal_distribution<double> normal(0.0, 1.0);
  Matrix X(2 * n, d);
  for (Eigen::Index i = 0; i < X.size(); ++i) X.data()[i] = normal(rng);
  Vector w(d);
  for (int j = 0; j < d; ++j) w[j] = normal(rng);
  Vector strength = X * w;
  const double scale = w.norm();
  for (Eigen::Index i = 0; i < strength.size(); ++i) strength[i] += label_noise * scale * normal(rng);
  std::vector<int> order(2 * n);
  for (int i = 0; i < 2 * n; ++i) order[i] = i;
  std::sort(order.begin(), order.end(), [&](int a, int b) { return strength[a] < strength[b]; });
  std::vector<int> level(2 * n);
  for (int r = 0; r < 2 * n; ++r) level[order[r]] = r * 4 / (2 * n);
  Problem p;
  p.X_train = X.topRows(n);
  p.X_test = X.bottomRows(n);
  p.level_train.assign(level.begin(), level.begin() + n);
  p.level_test.assign(level.begin() + n, level.end());
  return p;
}

// dlib: one ranking_pair per (higher level, lower level) holds all their cross pairs,
// the same pair set as pairs_from_classes without similar pairs.
Vector dlib_weights(const Matrix& X, const std::vector<int>& level, double C) {
  std::vector<dlib::ranking_pair<DlibSample>> data;
  for (int high = 1; high < 4; ++high)
    for (int low = 0; low < high; ++low) {
      dlib::ranking_pair<DlibSample> pair;
      for (int i = 0; i < X.rows(); ++i) {
        if (level[i] != high && level[i] != low) continue;
        DlibSample x(X.cols());
        for (int j = 0; j < X.cols(); ++j) x(j) = X(i, j);
        (level[i] == high ? pair.relevant : pair.nonrelevant).push_back(x);
      }
      data.push_back(pair);
    }
  dlib::svm_rank_trainer<dlib::linear_kernel<DlibSample>> trainer;
  trainer.set_c(C);
  const auto df = trainer.train(data);
  Vector w(X.cols());
  for (int j = 0; j < X.cols(); ++j) w[j] = df.basis_vectors(0)(j);
  return w;
}

// dlib's C weighs the average pair loss, ours the sum, so the same number means
// different things: dlib gets the best held-out result over a grid of C (a favourable
// comparison for dlib), ours runs with its default C.
TEST(RankSvmVersusDlib, HeldOutAccuracyWithinOnePoint) {
  for (const double noise : {0.1, 0.5}) {
    const Problem p = make_problem(300, 20, noise, 21);
    PairSampling ordered_only;
    ordered_only.include_similar = false;
    const PairSet train = pairs_from_classes(p.level_train, ordered_only);
    const PairSet test = pairs_from_classes(p.level_test, ordered_only);
    const LinearRanker ours = RankSvmTrainer{}.train(p.X_train, train);
    const double ours_accuracy = pairwise_accuracy(ours.score(p.X_test), test.ordered);
    double dlib_accuracy = 0.0, dlib_c = 0.0;
    for (const double c : {1.0, 10.0, 100.0, 1000.0}) {
      const double accuracy = pairwise_accuracy(p.X_test * dlib_weights(p.X_train, p.level_train, c), test.ordered);
      if (accuracy > dlib_accuracy) {
        dlib_accuracy = accuracy;
        dlib_c = c;
      }
    }
    std::printf("label noise %.1f: held-out pair accuracy ours %.4f, dlib %.4f (C = %g)\n", noise, ours_accuracy,
                dlib_accuracy, dlib_c);
    EXPECT_NEAR(ours_accuracy, dlib_accuracy, 0.01) << "label noise " << noise;
  }
}

}  // namespace
}  // namespace emotune
