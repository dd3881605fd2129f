#include "emotune/core/strength_regressor.h"

#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "emotune/core/metrics.h"

namespace emotune {
namespace {

// A smooth curve s -> R^40 with different shapes per output and per-output scales.
Matrix smooth_curve(const Vector& s) {
  Matrix Y(s.size(), 40);
  for (Eigen::Index i = 0; i < s.size(); ++i)
    for (int j = 0; j < 40; ++j)
      Y(i, j) = (1.0 + j) * std::sin(2.0 * s[i] + 0.3 * j) + 0.5 * j * s[i] * s[i] - 2.0 * j;
  return Y;
}

Vector uniform_strengths(int n, double low, double high, std::uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> u(low, high);
  Vector s(n);
  for (int i = 0; i < n; ++i) s[i] = u(rng);
  return s;
}

// RMS error of the prediction in units of each output's standard deviation.
double standardized_rms(const Matrix& predicted, const Matrix& truth) {
  const Vector mean = truth.colwise().mean();
  const Vector std_dev = ((truth.rowwise() - mean.transpose()).colwise().squaredNorm() / (truth.rows() - 1.0))
                             .cwiseSqrt()
                             .transpose();
  const Matrix scaled = (predicted - truth).array().rowwise() / std_dev.transpose().array();
  return std::sqrt(scaled.squaredNorm() / static_cast<double>(scaled.size()));
}

TEST(StrengthRegressor, MlpFitsASmoothCurveInFortyDimensions) {
  const Vector s_train = uniform_strengths(200, -1.0, 1.0, 1);
  std::mt19937_64 rng(2);
  std::normal_distribution<double> noise(0.0, 0.01);
  Matrix Y_train = smooth_curve(s_train);
  for (Eigen::Index i = 0; i < Y_train.size(); ++i) Y_train.data()[i] += noise(rng) * 10.0;
  RegressorReport report;
  const StrengthRegressor g = MlpRegressorTrainer{}.train(s_train, Y_train, &report);
  EXPECT_EQ(g.kind, StrengthRegressor::Kind::Mlp);
  EXPECT_EQ(g.output_dimension(), 40);
  // Held-out strengths inside the training range.
  const Vector s_test = uniform_strengths(100, -0.95, 0.95, 3);
  const double error = standardized_rms(g.predict(s_test), smooth_curve(s_test));
  EXPECT_LT(error, 0.02) << "held-out error in output standard deviations";
  // Accepted LM steps never increase the error.
  ASSERT_FALSE(report.mse.empty());
  for (std::size_t i = 1; i < report.mse.size(); ++i) EXPECT_LE(report.mse[i], report.mse[i - 1] * (1 + 1e-9));
  EXPECT_EQ(report.final_mse, report.mse.back());
}

TEST(StrengthRegressor, TailsContinueLinearlyWithTheEndSlope) {
  const Vector s = uniform_strengths(100, 0.0, 1.0, 4);
  const StrengthRegressor g = MlpRegressorTrainer{}.train(s, smooth_curve(s));
  const double h = 1e-6;
  for (const double end : {g.s_min, g.s_max}) {
    const double outward = end == g.s_max ? 1.0 : -1.0;
    const Vector at_end = g.predict(end);
    // Continuous at the end, and exactly linear beyond it.
    EXPECT_LT((g.predict(end + outward * 1e-9) - at_end).norm(), 1e-6);
    const Vector one = g.predict(end + outward * 1.0), two = g.predict(end + outward * 2.0);
    EXPECT_LT((two - 2.0 * one + at_end).norm(), 1e-9 * (1.0 + two.norm()));
    // The tail's slope is the fitted function's slope just inside the end.
    const Vector inside_slope = (at_end - g.predict(end - outward * h)) / (outward * h);
    const Vector tail_slope = (one - at_end) * outward;
    EXPECT_LT((inside_slope - tail_slope).norm(), 1e-4 * (1.0 + tail_slope.norm()));
  }
}

TEST(StrengthRegressor, TrainingIsDeterministicForASeed) {
  const Vector s = uniform_strengths(60, 0.0, 1.0, 5);
  const Matrix Y = smooth_curve(s);
  MlpRegressorTrainer trainer;
  trainer.max_iterations = 20;
  const StrengthRegressor a = trainer.train(s, Y), b = trainer.train(s, Y);
  EXPECT_EQ(a.W1, b.W1);
  EXPECT_EQ(a.W2, b.W2);
  trainer.seed = 2;
  EXPECT_NE(trainer.train(s, Y).W2, a.W2);
}

// The exact LM step, with a dense Jacobian built here independently of the trainer's
// Schur-complement solve: one trainer iteration must land on it.
TEST(StrengthRegressor, LmStepMatchesTheDenseSolve) {
  const Vector s = uniform_strengths(30, 0.0, 1.0, 6);
  const Matrix Y = smooth_curve(s).leftCols(3);
  MlpRegressorTrainer trainer;
  trainer.hidden_units = 4;
  trainer.max_iterations = 0;
  const StrengthRegressor start = trainer.train(s, Y);
  trainer.max_iterations = 1;
  const StrengthRegressor stepped = trainer.train(s, Y);

  const int N = 30, H = 4, D = 3, P = 2 * H + D * (H + 1);
  const Vector z = (s.array() - start.input_mean) / start.input_std;
  const Matrix Ys = (Y.rowwise() - start.output_mean.transpose()).array().rowwise() / start.output_std.transpose().array();
  Matrix J = Matrix::Zero(N * D, P);
  Vector e(N * D), theta(P);
  for (int k = 0; k < H; ++k) theta.segment(2 * k, 2) << start.W1[k], start.b1[k];
  for (int j = 0; j < D; ++j) theta.segment(2 * H + j * (H + 1), H + 1) << start.W2.row(j).transpose(), start.b2[j];
  for (int n = 0; n < N; ++n) {
    const Vector h = (start.W1 * z[n] + start.b1).array().tanh();
    for (int j = 0; j < D; ++j) {
      const int row = n * D + j;
      e[row] = start.W2.row(j).dot(h) + start.b2[j] - Ys(n, j);
      for (int k = 0; k < H; ++k) {
        const double dh = start.W2(j, k) * (1 - h[k] * h[k]);
        J(row, 2 * k) = dh * z[n];
        J(row, 2 * k + 1) = dh;
        J(row, 2 * H + j * (H + 1) + k) = h[k];
      }
      J(row, 2 * H + j * (H + 1) + H) = 1.0;
    }
  }
  // The first step is accepted at some mu = initial_mu * 10^m.
  double best = 1e300;
  for (double mu = trainer.initial_mu; mu <= 1e10; mu *= 10.0) {
    Matrix A = J.transpose() * J;
    A.diagonal().array() += mu + trainer.weight_decay;
    const Vector delta = A.ldlt().solve(-(J.transpose() * e + trainer.weight_decay * theta));
    const Vector next = theta + delta;
    double difference = 0.0;
    for (int k = 0; k < H; ++k)
      difference += std::abs(next[2 * k] - stepped.W1[k]) + std::abs(next[2 * k + 1] - stepped.b1[k]);
    for (int j = 0; j < D; ++j)
      difference += (next.segment(2 * H + j * (H + 1), H) - stepped.W2.row(j).transpose()).cwiseAbs().sum() +
                    std::abs(next[2 * H + j * (H + 1) + H] - stepped.b2[j]);
    best = std::min(best, difference);
  }
  EXPECT_LT(best, 1e-8);
}

TEST(StrengthRegressor, LinearTrainerFitsALineExactly) {
  const Vector s = uniform_strengths(5, -2.0, 3.0, 7);
  Matrix Y(5, 3);
  for (int i = 0; i < 5; ++i) Y.row(i) << 1.0 + 2.0 * s[i], -3.0 * s[i], 4.0;  // last column constant
  const StrengthRegressor g = LinearRegressorTrainer{}.train(s, Y);
  EXPECT_EQ(g.kind, StrengthRegressor::Kind::Linear);
  for (const double t : {-10.0, 0.0, 0.7, 10.0}) {
    const Vector expected = (Vector(3) << 1.0 + 2.0 * t, -3.0 * t, 4.0).finished();
    EXPECT_LT((g.predict(t) - expected).norm(), 1e-5 * (1.0 + std::abs(t)));
  }
}

TEST(StrengthRegressor, TinyDataFallsBackToTheLinearFit) {
  const Vector few = uniform_strengths(5, 0.0, 1.0, 8), many = uniform_strengths(30, 0.0, 1.0, 9);
  EXPECT_EQ(train_strength_regressor(few, smooth_curve(few)).kind, StrengthRegressor::Kind::Linear);
  EXPECT_EQ(train_strength_regressor(many, smooth_curve(many)).kind, StrengthRegressor::Kind::Mlp);
  // One sample: a constant map.
  const StrengthRegressor single = LinearRegressorTrainer{}.train(Vector::Constant(1, 0.5), Matrix::Ones(1, 2));
  EXPECT_LT((single.predict(3.0) - Vector::Ones(2)).norm(), 1e-12);
}

TEST(StrengthRegressor, BadInputIsRefused) {
  const Vector s = uniform_strengths(10, 0.0, 1.0, 10);
  EXPECT_THROW(MlpRegressorTrainer{}.train(s, Matrix::Zero(9, 2)), emotune::InvalidArgument);
  EXPECT_THROW(MlpRegressorTrainer{}.train(s.head(1), Matrix::Zero(1, 2)), emotune::InvalidArgument);
  Matrix Y = Matrix::Zero(10, 2);
  Y(3, 1) = std::nan("");
  EXPECT_THROW(MlpRegressorTrainer{}.train(s, Y), emotune::InvalidArgument);
  EXPECT_THROW(LinearRegressorTrainer{}.train(Vector(), Matrix()), emotune::InvalidArgument);
  const StrengthRegressor g = LinearRegressorTrainer{}.train(s, Matrix::Ones(10, 2));
  EXPECT_THROW(g.predict(std::nan("")), emotune::InvalidArgument);
}

}  // namespace
}  // namespace emotune
