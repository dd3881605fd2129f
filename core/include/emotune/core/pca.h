#pragma once
// Principal component analysis: PcaTrainer (settings) -> Pca (learned value).
#include "emotune/core/types.h"

namespace emotune {

// A fitted PCA basis. A value type, cheap to copy; const methods may be called from many
// threads at once. project / reconstruct are inverse on the kept subspace.
struct Pca {
  Vector mean;                 // d
  Matrix components;           // d x k, orthonormal columns, by decreasing variance
  Vector explained_variance;   // k, variance along each component (n - 1 normalisation)
  double total_variance = 0.0; // sum of the variances of all d input dimensions

  int input_dimension() const { return static_cast<int>(mean.size()); }
  int output_dimension() const { return static_cast<int>(components.cols()); }
  // explained_variance.sum() / total_variance (1 when total_variance is 0).
  double kept_variance_ratio() const;
  // requires: X.cols() / x.size() == input_dimension() for project, Y.cols() / y.size()
  // == output_dimension() for reconstruct. throws: InvalidArgument otherwise.
  Matrix project(const Matrix& X) const;        // n x d -> n x k
  Matrix reconstruct(const Matrix& Y) const;    // n x k -> n x d
  Vector project(const Vector& x) const;
  Vector reconstruct(const Vector& y) const;
  // Other Eigen expressions: a compile-time column vector is one sample, anything else
  // samples in rows (resolves what would otherwise be ambiguous, e.g. X.row(i).transpose()).
  template <class Derived>
  auto project(const Eigen::MatrixBase<Derived>& x) const {
    if constexpr (Derived::ColsAtCompileTime == 1) return project(Vector(x)); else return project(Matrix(x));
  }
  template <class Derived>
  auto reconstruct(const Eigen::MatrixBase<Derived>& y) const {
    if constexpr (Derived::ColsAtCompileTime == 1) return reconstruct(Vector(y)); else return reconstruct(Matrix(y));
  }
};

// Exactly one of `components` (> 0) or `kept_variance` (in (0, 1]) chooses the dimension;
// with `kept_variance` the smallest k reaching that share is used. k never exceeds
// min(n - 1, d) nor the numerical rank of the centred data (directions of zero variance
// are not determined by the data), and is at least 1: constant data gives one unit
// component with zero variance. Solved by an eigendecomposition of the d x d covariance,
// or of the n x n Gram matrix when n < d. Each component's largest entry is positive.
// Settings only: cheap to copy; train() is const and may run on many threads at once.
struct PcaTrainer {
  int components = 0;
  double kept_variance = 0.0;
  // X: n x d samples (rows). ensures: mean is X's column mean; the result is the same
  // for the same X and settings. throws: InvalidArgument on n < 2, d < 1, non-finite X,
  // neither or both of components / kept_variance set, or kept_variance > 1.
  Pca train(const Matrix& X) const;
};

}  // namespace emotune
