#include "emotune/core/pca.h"

#include <gtest/gtest.h>

#include <random>

#include "emotune/core/metrics.h"

namespace emotune {
namespace {

// n samples in d dimensions with variance concentrated on `rank` directions plus noise.
Matrix low_rank_data(int n, int d, int rank, double noise, std::uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::normal_distribution<double> normal(0.0, 1.0);
  Matrix latent(n, rank), mixing(rank, d), X(n, d);
  for (int i = 0; i < n; ++i)
    for (int r = 0; r < rank; ++r) latent(i, r) = normal(rng) * (rank - r);
  for (int r = 0; r < rank; ++r)
    for (int j = 0; j < d; ++j) mixing(r, j) = normal(rng);
  for (int i = 0; i < n; ++i)
    for (int j = 0; j < d; ++j) X(i, j) = noise * normal(rng) + 3.0;
  X += latent * mixing;
  return X;
}

double sample_total_variance(const Matrix& X) {
  return (X.rowwise() - X.colwise().mean()).squaredNorm() / static_cast<double>(X.rows() - 1);
}

TEST(Pca, FullRankRoundTripIsExact) {
  for (const auto& shape : {std::pair<int, int>{50, 8}, std::pair<int, int>{8, 50}}) {  // covariance and Gram paths
    const Matrix X = low_rank_data(shape.first, shape.second, 8, 0.5, 1);
    PcaTrainer trainer;
    trainer.components = 100;  // more than possible: clamped to min(n - 1, d)
    const Pca pca = trainer.train(X);
    const int expected = std::min(shape.first - 1, shape.second);
    ASSERT_EQ(pca.output_dimension(), expected);
    EXPECT_TRUE((pca.components.transpose() * pca.components).isIdentity(1e-10));
    EXPECT_LT(rms_error(pca.reconstruct(pca.project(X)), X), 1e-9);
    EXPECT_NEAR(pca.kept_variance_ratio(), 1.0, 1e-10);
    EXPECT_NEAR(pca.total_variance, sample_total_variance(X), 1e-9 * pca.total_variance);
  }
}

TEST(Pca, VarianceBookkeepingByCount) {
  const Matrix X = low_rank_data(300, 20, 4, 0.1, 2);
  const Pca pca = PcaTrainer{3}.train(X);
  ASSERT_EQ(pca.output_dimension(), 3);
  // Explained variance is decreasing and equals the variance of the projections.
  const Matrix Y = pca.project(X);
  for (int c = 0; c < 3; ++c) {
    const double variance = (Y.col(c).array() - Y.col(c).mean()).square().sum() / 299.0;
    EXPECT_NEAR(pca.explained_variance[c], variance, 1e-9 * variance);
    if (c > 0) {
      EXPECT_LE(pca.explained_variance[c], pca.explained_variance[c - 1]);
    }
  }
  // Kept plus residual variance is the total.
  const double residual = (X - pca.reconstruct(Y)).squaredNorm() / 299.0;
  EXPECT_NEAR(pca.explained_variance.sum() + residual, pca.total_variance, 1e-9 * pca.total_variance);
  EXPECT_NEAR(pca.kept_variance_ratio(), pca.explained_variance.sum() / pca.total_variance, 1e-12);
}

TEST(Pca, KeptVarianceChoosesTheSmallestSufficientCount) {
  const Matrix X = low_rank_data(200, 30, 5, 0.2, 3);
  const Pca full = PcaTrainer{30}.train(X);
  for (const double wanted : {0.5, 0.9, 0.99, 1.0}) {
    PcaTrainer trainer;
    trainer.kept_variance = wanted;
    const Pca pca = trainer.train(X);
    const int k = pca.output_dimension();
    EXPECT_GE(pca.kept_variance_ratio(), wanted * (1 - 1e-9)) << wanted;
    if (k > 1) {  // one component fewer would not do
      EXPECT_LT(full.explained_variance.head(k - 1).sum() / full.total_variance, wanted) << wanted;
    }
  }
}

TEST(Pca, GramAndCovariancePathsAgree) {
  // Same data, once with n < d (Gram trick) and once padded with copies to n > d.
  const Matrix X = low_rank_data(12, 20, 3, 0.3, 4);
  Matrix tall(36, 20);
  tall << X, X, X;
  const Pca gram = PcaTrainer{3}.train(X), covariance = PcaTrainer{3}.train(tall);
  // Copies rescale the variances but leave the directions unchanged.
  EXPECT_LT((gram.components - covariance.components).norm(), 1e-8);
}

TEST(Pca, ProjectionIsDeterministicInSign) {
  const Matrix X = low_rank_data(40, 6, 3, 0.3, 5);
  const Pca pca = PcaTrainer{3}.train(X);
  for (int c = 0; c < 3; ++c) {
    Eigen::Index largest;
    pca.components.col(c).cwiseAbs().maxCoeff(&largest);
    EXPECT_GT(pca.components(largest, c), 0.0);
  }
}

TEST(Pca, ConstantDataGivesOneZeroVarianceComponent) {
  const Matrix X = Matrix::Constant(5, 3, 2.0);
  const Pca pca = PcaTrainer{2}.train(X);
  EXPECT_EQ(pca.output_dimension(), 1);
  EXPECT_EQ(pca.explained_variance[0], 0.0);
  EXPECT_EQ(pca.kept_variance_ratio(), 1.0);
  EXPECT_LT(rms_error(pca.reconstruct(pca.project(X)), X), 1e-12);
}

TEST(Pca, VectorOverloadsMatchTheMatrixOnes) {
  const Matrix X = low_rank_data(30, 5, 2, 0.3, 6);
  const Pca pca = PcaTrainer{2}.train(X);
  const Vector x = X.row(3).transpose();
  EXPECT_LT((pca.project(x) - pca.project(X).row(3).transpose()).norm(), 1e-12);
  const Vector y = pca.project(x);
  EXPECT_LT((pca.reconstruct(y) - pca.reconstruct(Matrix(y.transpose())).row(0).transpose()).norm(), 1e-12);
}

TEST(Pca, BadInputIsRefused) {
  EXPECT_THROW(PcaTrainer{2}.train(Matrix::Zero(1, 3)), emotune::InvalidArgument);
  PcaTrainer both;
  both.components = 2;
  both.kept_variance = 0.5;
  EXPECT_THROW(both.train(Matrix::Random(5, 3)), emotune::InvalidArgument);
  EXPECT_THROW(PcaTrainer{}.train(Matrix::Random(5, 3)), emotune::InvalidArgument);
  PcaTrainer too_much;
  too_much.kept_variance = 1.5;
  EXPECT_THROW(too_much.train(Matrix::Random(5, 3)), emotune::InvalidArgument);
  const Pca pca = PcaTrainer{2}.train(Matrix::Random(5, 3));
  EXPECT_THROW(pca.project(Matrix(Matrix::Zero(2, 4))), emotune::InvalidArgument);
  EXPECT_THROW(pca.reconstruct(Vector(Vector::Zero(3))), emotune::InvalidArgument);
}

}  // namespace
}  // namespace emotune
