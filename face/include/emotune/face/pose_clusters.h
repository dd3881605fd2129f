#pragma once
// Pose clusters: k-means on the jaw-contour pose features (PoseClusterTrainer -> PoseClusters).
#include <cstdint>
#include <vector>

#include <opencv2/core/persistence.hpp>

#include "emotune/core/model_io.h"
#include "emotune/core/types.h"

namespace emotune {

// k centroids in pose-feature space; a face belongs to the nearest (Euclidean). A value,
// cheap to copy; const methods may be called from many threads at once.
struct PoseClusters {
  Matrix centroids;  // k x kPoseFeatureDimension

  int size() const { return static_cast<int>(centroids.rows()); }
  // requires pose.size() == centroids.cols() and size() > 0 (else InvalidArgument)
  int nearest(const Eigen::Ref<const Vector>& pose) const;
  std::vector<int> assign(const Matrix& poses) const;  // one row per face; throws as nearest
};

// k-means (cv::kmeans, k-means++ seeding) from a fixed seed: the same data and settings
// always give the same clusters, numbered by decreasing size.
struct PoseClusterTrainer {
  int clusters = 12;
  int attempts = 3;
  int max_iterations = 100;
  std::uint64_t seed = 1;
  // Throws InvalidArgument if clusters < 1, poses has fewer rows than `clusters` or
  // non-finite values.
  PoseClusters train(const Matrix& poses) const;
};

void write_pose_clusters(cv::FileStorage& fs, const std::string& key, const PoseClusters& c);
// Throws ModelFormatError (via `r`) for a bad map; the dimension must match
// `expected_dimension` when >= 0.
PoseClusters read_pose_clusters(const ModelReader& r, int expected_dimension = -1);

}  // namespace emotune
