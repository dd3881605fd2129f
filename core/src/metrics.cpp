#include "emotune/core/metrics.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numeric>
#include <string>

namespace emotune {
namespace {

void require_same_shape(const Matrix& A, const Matrix& B, const char* what) {
  if (A.rows() != B.rows() || A.cols() != B.cols())
    throw InvalidArgument(std::string(what) + ": shapes differ (" + std::to_string(A.rows()) + "x" +
                          std::to_string(A.cols()) + " vs " + std::to_string(B.rows()) + "x" +
                          std::to_string(B.cols()) + ")");
}

// Ranks 1..n with ties given the average of the ranks they span.
std::vector<double> average_ranks(const std::vector<double>& v) {
  std::vector<std::size_t> order(v.size());
  std::iota(order.begin(), order.end(), std::size_t{0});
  std::stable_sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) { return v[a] < v[b]; });
  std::vector<double> rank(v.size());
  for (std::size_t i = 0; i < order.size();) {
    std::size_t j = i;
    while (j + 1 < order.size() && v[order[j + 1]] == v[order[i]]) ++j;
    const double average = 0.5 * static_cast<double>(i + j) + 1.0;
    for (std::size_t k = i; k <= j; ++k) rank[order[k]] = average;
    i = j + 1;
  }
  return rank;
}

}  // namespace

double pairwise_accuracy(const Vector& scores, const std::vector<RankPair>& ordered) {
  if (ordered.empty()) return std::numeric_limits<double>::quiet_NaN();
  double correct = 0.0;
  for (const auto& p : ordered) {
    if (p.higher < 0 || p.lower < 0 || p.higher >= scores.size() || p.lower >= scores.size())
      throw InvalidArgument("pairwise_accuracy: pair index out of range");
    const double h = scores[p.higher], l = scores[p.lower];
    correct += h > l ? 1.0 : (h == l ? 0.5 : 0.0);
  }
  return correct / static_cast<double>(ordered.size());
}

double rms_error(const Matrix& A, const Matrix& B) {
  require_same_shape(A, B, "rms_error");
  if (A.size() == 0) return std::numeric_limits<double>::quiet_NaN();
  return std::sqrt((A - B).squaredNorm() / static_cast<double>(A.size()));
}

double mean_row_error(const Matrix& A, const Matrix& B) {
  require_same_shape(A, B, "mean_row_error");
  if (A.rows() == 0) return std::numeric_limits<double>::quiet_NaN();
  return (A - B).rowwise().norm().mean();
}

double spearman_rho(const std::vector<double>& a, const std::vector<double>& b) {
  if (a.size() != b.size()) throw InvalidArgument("spearman_rho: sequences differ in length");
  const double nan = std::numeric_limits<double>::quiet_NaN();
  if (a.size() < 2) return nan;
  const std::vector<double> ra = average_ranks(a), rb = average_ranks(b);
  const Eigen::Map<const Vector> x(ra.data(), static_cast<Eigen::Index>(ra.size()));
  const Eigen::Map<const Vector> y(rb.data(), static_cast<Eigen::Index>(rb.size()));
  const Vector xc = x.array() - x.mean(), yc = y.array() - y.mean();
  const double denominator = xc.norm() * yc.norm();
  return denominator > 0.0 ? xc.dot(yc) / denominator : nan;  // a constant sequence has no ranking
}

}  // namespace emotune
