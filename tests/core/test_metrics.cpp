#include "emotune/core/metrics.h"

#include <gtest/gtest.h>

#include <cmath>

namespace emotune {
namespace {

TEST(Metrics, PairwiseAccuracyCountsTiesAsHalf) {
  const Vector scores = (Vector(4) << 3.0, 1.0, 2.0, 2.0).finished();
  const std::vector<RankPair> pairs = {{0, 1}, {1, 0}, {2, 3}, {0, 2}};
  EXPECT_DOUBLE_EQ(pairwise_accuracy(scores, pairs), (1.0 + 0.0 + 0.5 + 1.0) / 4.0);
  EXPECT_TRUE(std::isnan(pairwise_accuracy(scores, {})));
  EXPECT_THROW(pairwise_accuracy(scores, {{0, 4}}), emotune::InvalidArgument);
}

TEST(Metrics, ReconstructionErrors) {
  const Matrix A = (Matrix(2, 2) << 0, 0, 0, 0).finished();
  const Matrix B = (Matrix(2, 2) << 3, 4, 0, 0).finished();
  EXPECT_DOUBLE_EQ(rms_error(A, B), std::sqrt(25.0 / 4.0));
  EXPECT_DOUBLE_EQ(mean_row_error(A, B), 2.5);  // rows: 5 and 0
  EXPECT_THROW(rms_error(A, Matrix::Zero(2, 3)), emotune::InvalidArgument);
  EXPECT_THROW(mean_row_error(A, Matrix::Zero(3, 2)), emotune::InvalidArgument);
}

TEST(Metrics, SpearmanUsesAverageRanks) {
  EXPECT_DOUBLE_EQ(spearman_rho({1, 2, 3, 4}, {10, 20, 30, 40}), 1.0);
  EXPECT_DOUBLE_EQ(spearman_rho({1, 2, 3, 4}, {4, 3, 2, 1}), -1.0);
  // Monotone but non-linear: still 1.
  EXPECT_DOUBLE_EQ(spearman_rho({1, 2, 3, 4}, {1, 8, 27, 64}), 1.0);
  // With ties: ranks of b are 1.5, 1.5, 3, 4; Pearson of (1,2,3,4) and those.
  const double rho = spearman_rho({1, 2, 3, 4}, {5, 5, 6, 7});
  EXPECT_NEAR(rho, 0.9486832980505138, 1e-12);
  EXPECT_TRUE(std::isnan(spearman_rho({1, 1, 1}, {1, 2, 3})));
  EXPECT_TRUE(std::isnan(spearman_rho({1}, {2})));
  EXPECT_THROW(spearman_rho({1, 2}, {1}), emotune::InvalidArgument);
}

}  // namespace
}  // namespace emotune
