#include "emotune/core/pca.h"

#include <algorithm>
#include <cmath>
#include <string>

namespace emotune {
namespace {

// Eigenvalues below this share of the largest one are numerically zero: their
// directions are not determined by the data and are never kept.
constexpr double kRankTolerance = 1e-12;
// Components whose Gram matrix is further than this from the identity are orthonormalized
// (a model file refuses them beyond 1e-6; closer ones are left bit for bit as they are).
constexpr double kOrthonormalTolerance = 1e-7;  // below model_io's 1e-6 check

// Makes each component's largest-magnitude entry positive, so a fit is reproducible
// regardless of the eigensolver's sign choice.
void fix_signs(Matrix& components) {
  for (Eigen::Index c = 0; c < components.cols(); ++c) {
    Eigen::Index largest = 0;
    components.col(c).cwiseAbs().maxCoeff(&largest);
    if (components(largest, c) < 0) components.col(c) *= -1.0;
  }
}

}  // namespace

double Pca::kept_variance_ratio() const {
  return total_variance > 0.0 ? explained_variance.sum() / total_variance : 1.0;
}

Matrix Pca::project(const Matrix& X) const {
  if (X.cols() != input_dimension())
    throw InvalidArgument("Pca::project: expected " + std::to_string(input_dimension()) +
                          " columns, got " + std::to_string(X.cols()));
  return (X.rowwise() - mean.transpose()) * components;
}

Matrix Pca::reconstruct(const Matrix& Y) const {
  if (Y.cols() != output_dimension())
    throw InvalidArgument("Pca::reconstruct: expected " + std::to_string(output_dimension()) +
                          " columns, got " + std::to_string(Y.cols()));
  return (Y * components.transpose()).rowwise() + mean.transpose();
}

Vector Pca::project(const Vector& x) const {
  if (x.size() != input_dimension())
    throw InvalidArgument("Pca::project: expected " + std::to_string(input_dimension()) +
                          " values, got " + std::to_string(x.size()));
  return components.transpose() * (x - mean);
}

Vector Pca::reconstruct(const Vector& y) const {
  if (y.size() != output_dimension())
    throw InvalidArgument("Pca::reconstruct: expected " + std::to_string(output_dimension()) +
                          " values, got " + std::to_string(y.size()));
  return components * y + mean;
}

Pca PcaTrainer::train(const Matrix& X) const {
  const bool by_count = components > 0, by_variance = kept_variance > 0.0;
  if (by_count == by_variance)
    throw InvalidArgument("PcaTrainer: set exactly one of components (> 0) or kept_variance");
  if (by_variance && kept_variance > 1.0)
    throw InvalidArgument("PcaTrainer: kept_variance must be in (0, 1], got " + std::to_string(kept_variance));
  const Eigen::Index n = X.rows(), d = X.cols();
  if (n < 2 || d < 1)
    throw InvalidArgument("PcaTrainer: need at least 2 samples and 1 dimension, got " +
                          std::to_string(n) + "x" + std::to_string(d));
  if (!X.allFinite()) throw InvalidArgument("PcaTrainer: non-finite input values");

  Pca pca;
  pca.mean = X.colwise().mean().transpose();
  const Matrix Xc = X.rowwise() - pca.mean.transpose();
  const double scale = 1.0 / static_cast<double>(n - 1);
  pca.total_variance = Xc.squaredNorm() * scale;

  // Eigen-decompose the smaller of the d x d covariance and the n x n Gram matrix
  // (the Gram trick: Xc^T u / sqrt((n-1) lambda) are the covariance's eigenvectors).
  const bool gram = n < d;
  Matrix S(gram ? n : d, gram ? n : d);
  S.setZero();
  if (gram)
    S.selfadjointView<Eigen::Lower>().rankUpdate(Xc, scale);
  else
    S.selfadjointView<Eigen::Lower>().rankUpdate(Xc.transpose(), scale);
  Eigen::SelfAdjointEigenSolver<Matrix> eig(S);  // reads the lower triangle only
  const Vector values = eig.eigenvalues().reverse();  // decreasing
  const double largest = std::max(values(0), 0.0);
  Eigen::Index rank = 0;
  while (rank < values.size() && values(rank) > kRankTolerance * largest && largest > 0.0) ++rank;

  Eigen::Index k = std::min<Eigen::Index>(std::min(n - 1, d), rank);
  if (by_count) {
    k = std::min<Eigen::Index>(k, components);
  } else if (rank > 0) {
    // Smallest k reaching the wanted share (a relative slack absorbs rounding at 1.0).
    double kept = 0.0;
    Eigen::Index needed = 0;
    while (needed < k && kept < kept_variance * pca.total_variance * (1.0 - 1e-12)) kept += values(needed++);
    k = std::max<Eigen::Index>(needed, 1);
  }

  if (rank == 0) {  // constant data: any unit direction, with zero variance
    pca.components = Matrix::Identity(d, 1);
    pca.explained_variance = Vector::Zero(1);
    return pca;
  }
  k = std::max<Eigen::Index>(k, 1);
  const Matrix vectors = eig.eigenvectors().rowwise().reverse().leftCols(k);
  pca.explained_variance = values.head(k);
  if (gram) {
    pca.components = Xc.transpose() * vectors;
    for (Eigen::Index c = 0; c < k; ++c) pca.components.col(c).normalize();
    // Directions of variance near the rank tolerance come out of the Gram trick far from
    // orthogonal (their error grows as largest / own eigenvalue: low-rank data such as
    // takes of one repeated cycle): orthonormalized again, each column keeping its sign.
    if (!(pca.components.transpose() * pca.components).isIdentity(kOrthonormalTolerance)) {
      const Matrix q = pca.components.householderQr().householderQ() * Matrix::Identity(d, k);
      for (Eigen::Index c = 0; c < k; ++c)
        pca.components.col(c) = q.col(c).dot(pca.components.col(c)) < 0 ? Vector(-q.col(c)) : Vector(q.col(c));
    }
  } else {
    pca.components = vectors;
  }
  fix_signs(pca.components);
  return pca;
}

}  // namespace emotune
