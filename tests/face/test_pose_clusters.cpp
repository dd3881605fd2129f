#include <gtest/gtest.h>

#include <random>

#include "emotune/face/pose_clusters.h"

namespace emotune {
namespace {

// Three well separated blobs of sizes 60, 40, 20 in 34 dimensions.
Matrix blobs(std::uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::normal_distribution<double> noise(0.0, 0.05);
  Matrix X(120, 34);
  for (int i = 0; i < 120; ++i) {
    const int blob = i < 60 ? 0 : i < 100 ? 1 : 2;
    for (int j = 0; j < 34; ++j) X(i, j) = (j == blob ? 3.0 : 0.0) + noise(rng);
  }
  return X;
}

TEST(PoseClusters, FindsSeparatedBlobsNumberedBySize) {
  const Matrix X = blobs(3);
  PoseClusterTrainer trainer;
  trainer.clusters = 3;
  const PoseClusters c = trainer.train(X);
  ASSERT_EQ(c.size(), 3);
  const std::vector<int> label = c.assign(X);
  for (int i = 0; i < 120; ++i) EXPECT_EQ(label[i], i < 60 ? 0 : i < 100 ? 1 : 2) << "face " << i;
}

TEST(PoseClusters, SameSeedSameClusters) {
  const Matrix X = blobs(5);
  PoseClusterTrainer trainer;
  trainer.clusters = 5;
  EXPECT_EQ(trainer.train(X).centroids, trainer.train(X).centroids);
}

TEST(PoseClusters, RefusesTooFewFacesAndBadInput) {
  PoseClusterTrainer trainer;
  EXPECT_THROW(trainer.train(Matrix::Zero(5, 34)), emotune::InvalidArgument);
  Matrix X = blobs(1);
  X(3, 3) = std::nan("");
  EXPECT_THROW(trainer.train(X), emotune::InvalidArgument);
  EXPECT_THROW(PoseClusters{}.nearest(Vector::Zero(34)), emotune::InvalidArgument);
}

}  // namespace
}  // namespace emotune
