#pragma once
// Synthetic data for the core tests: samples whose true attribute strength is a known
// linear function, so every learner has a right answer to find.
#include <algorithm>
#include <random>
#include <vector>

#include "emotune/core/types.h"

namespace emotune::testing {

struct LinearAttributeData {
  Matrix X;                  // n x d
  Vector true_weights;       // d
  Vector strength;           // n, X * true_weights
  std::vector<int> level;    // n, quartile class of the strength (0..classes-1)
};

// Gaussian samples; strength = X w_true; `classes` equal-size classes by strength rank.
inline LinearAttributeData make_linear_attribute_data(int n, int d, int classes, std::uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::normal_distribution<double> normal(0.0, 1.0);
  LinearAttributeData data;
  data.X.resize(n, d);
  for (int i = 0; i < n; ++i)
    for (int j = 0; j < d; ++j) data.X(i, j) = normal(rng);
  data.true_weights.resize(d);
  for (int j = 0; j < d; ++j) data.true_weights[j] = normal(rng);
  data.strength = data.X * data.true_weights;
  std::vector<int> order(n);
  for (int i = 0; i < n; ++i) order[i] = i;
  std::sort(order.begin(), order.end(), [&](int a, int b) { return data.strength[a] < data.strength[b]; });
  data.level.assign(n, 0);
  for (int r = 0; r < n; ++r) data.level[order[r]] = r * classes / n;
  return data;
}

inline std::vector<double> to_std(const Vector& v) { return std::vector<double>(v.data(), v.data() + v.size()); }

}  // namespace emotune::testing
