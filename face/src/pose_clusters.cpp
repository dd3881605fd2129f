#include "emotune/face/pose_clusters.h"

#include <algorithm>
#include <numeric>

#include <opencv2/core.hpp>

namespace emotune {

int PoseClusters::nearest(const Eigen::Ref<const Vector>& pose) const {
  if (size() == 0 || pose.size() != centroids.cols())
    throw InvalidArgument("PoseClusters::nearest: no clusters or wrong pose dimension");
  Eigen::Index best = 0;
  (centroids.rowwise() - pose.transpose()).rowwise().squaredNorm().minCoeff(&best);
  return static_cast<int>(best);
}

std::vector<int> PoseClusters::assign(const Matrix& poses) const {
  std::vector<int> out(static_cast<std::size_t>(poses.rows()));
  for (Eigen::Index i = 0; i < poses.rows(); ++i) out[static_cast<std::size_t>(i)] = nearest(poses.row(i).transpose());
  return out;
}

PoseClusters PoseClusterTrainer::train(const Matrix& poses) const {
  if (clusters < 1 || poses.rows() < clusters)
    throw InvalidArgument("PoseClusterTrainer: need at least as many faces as clusters");
  if (!poses.allFinite()) throw InvalidArgument("PoseClusterTrainer: non-finite pose features");
  cv::Mat data(static_cast<int>(poses.rows()), static_cast<int>(poses.cols()), CV_32F);
  for (int i = 0; i < data.rows; ++i)
    for (int j = 0; j < data.cols; ++j) data.at<float>(i, j) = static_cast<float>(poses(i, j));
  // cv::kmeans draws from the thread's cv::theRNG(); seed it for repeatable clusters.
  cv::RNG& rng = cv::theRNG();
  const cv::RNG saved = rng;
  rng.state = seed;
  cv::Mat labels, centers;
  cv::kmeans(data, clusters, labels,
             cv::TermCriteria(cv::TermCriteria::COUNT | cv::TermCriteria::EPS, max_iterations, 1e-6), attempts,
             cv::KMEANS_PP_CENTERS, centers);
  rng = saved;

  std::vector<int> count(static_cast<std::size_t>(clusters), 0);
  for (int i = 0; i < labels.rows; ++i) ++count[static_cast<std::size_t>(labels.at<int>(i))];
  std::vector<int> order(static_cast<std::size_t>(clusters));
  std::iota(order.begin(), order.end(), 0);
  std::stable_sort(order.begin(), order.end(), [&](int a, int b) { return count[a] > count[b]; });
  PoseClusters result;
  result.centroids.resize(clusters, poses.cols());
  for (int k = 0; k < clusters; ++k)
    for (int j = 0; j < centers.cols; ++j) result.centroids(k, j) = centers.at<float>(order[k], j);
  return result;
}

void write_pose_clusters(cv::FileStorage& fs, const std::string& key, const PoseClusters& c) {
  fs << key << "{";
  write_matrix(fs, "centroids", c.centroids);
  fs << "}";
}

PoseClusters read_pose_clusters(const ModelReader& r, int expected_dimension) {
  PoseClusters c;
  c.centroids = r.matrix("centroids", -1, expected_dimension);
  if (c.centroids.rows() < 1) r.fail("centroids", "expected at least one cluster");
  return c;
}

}  // namespace emotune
