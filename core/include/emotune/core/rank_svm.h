#pragma once
// Relative-attribute ranker: RankSvmTrainer (settings) -> LinearRanker (learned value).
//
// Thread safety: both are plain values, cheap to copy; their const methods (score, train)
// may be called from many threads at once.
#include <vector>

#include "emotune/core/pairs.h"
#include "emotune/core/types.h"

namespace emotune {

// A learned linear ranking function r(x) = w . x. Cheap to copy, score with and save.
// score_mean / score_std are the mean and (sample) standard deviation of r over the
// training samples that appear in a pair (std floored at 1e-12), so zscore() reports
// strengths comparable across separately trained rankers.
struct LinearRanker {
  Vector weights;
  double score_mean = 0.0;
  double score_std = 1.0;

  int dimension() const { return static_cast<int>(weights.size()); }
  // requires x.size() == dimension() (else InvalidArgument)
  double score(const Eigen::Ref<const Vector>& x) const;
  // one score per row; requires X.cols() == dimension() (else InvalidArgument)
  Vector score(const Matrix& X) const;
  // Any other Eigen expression: a column vector (compile-time one column) is one
  // sample, anything else a matrix of samples in rows. (Without this, score(v) for a
  // Vector or e.g. X.row(i).transpose() would be ambiguous between the two above.)
  template <class Derived>
  auto score(const Eigen::MatrixBase<Derived>& x) const {
    if constexpr (Derived::ColsAtCompileTime == 1)
      return score(Eigen::Ref<const Vector>(x));
    else
      return score(Matrix(x));
  }
  double zscore(const Eigen::Ref<const Vector>& x) const { return (score(x) - score_mean) / score_std; }
};

// What one training run did, for tests and reports.
struct RankSvmReport {
  int iterations = 0;
  bool converged = false;
  std::vector<double> objective;  // objective value after each Newton step (first = start)
  int cg_iterations = 0;          // conjugate-gradient steps in all (iterative solver only)
};

// Solves the paper's Eq. 6 (Parikh & Grauman 2011) in the primal with Newton's method
// (Chapelle 2007):
//   min_w 1/2 |w|^2 + C ( sum_ordered max(0, 1 - w.(x_h - x_l))^2 + sum_similar (w.(x_i - x_j))^2 )
// Similar pairs are penalised in both directions. The pairs x features difference matrix
// is never formed: with L the n x n Laplacian of the active pairs (ordered pairs inside
// the margin, all similar pairs) the Hessian is I + 2C X^T L X. Each Newton step is
// solved either exactly (factorizing the d x d Hessian, or for d > n the n x n system
// on the Gram matrix X X^T) or by preconditioned conjugate gradients on Hessian-vector
// products (truncated Newton; for d > n on the coefficients of w = X^T a), whichever
// is cheaper for the sizes; an exact line search on the piecewise quadratic makes the
// objective decrease monotonically. Memory is O(n d + pairs + min(n, d)^2).
class RankSvmTrainer {
 public:
  double C = 0.1;              // weight of the pair losses against 1/2 |w|^2
  int max_iterations = 50;     // Newton steps
  double tolerance = 1e-6;     // stop when the relative objective decrease is below this
  // How Newton steps are solved; Automatic picks the cheapest for n, d and the pair count.
  enum class Solver { Automatic, Exact, ConjugateGradients };
  Solver solver = Solver::Automatic;

  // X: n x d samples (rows); pairs index rows of X. Throws InvalidArgument on an empty
  // pair set, an empty X, an index out of range, non-finite X or C not positive and finite.
  LinearRanker train(const Matrix& X, const PairSet& pairs, RankSvmReport* report = nullptr) const;
};

}  // namespace emotune
