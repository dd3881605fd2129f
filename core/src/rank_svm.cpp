#include "emotune/core/rank_svm.h"

#include <Eigen/SparseCore>
#include <algorithm>
#include <cmath>
#include <memory>
#include <string>

namespace emotune {

double LinearRanker::score(const Eigen::Ref<const Vector>& x) const {
  if (x.size() != weights.size())
    throw InvalidArgument("LinearRanker::score: expected " + std::to_string(weights.size()) +
                          " values, got " + std::to_string(x.size()));
  return weights.dot(x);
}

Vector LinearRanker::score(const Matrix& X) const {
  if (X.cols() != weights.size())
    throw InvalidArgument("LinearRanker::score: expected " + std::to_string(weights.size()) +
                          " columns, got " + std::to_string(X.cols()));
  return X * weights;
}

namespace {

using SparseMatrix = Eigen::SparseMatrix<double>;

// The pair losses as functions of the scores f = X w, shared by the gradient, the
// Hessian and the line search.
class PairLoss {
 public:
  PairLoss(const PairSet& pairs, double C) : pairs_(pairs), C_(C) {}

  // C * (sum_ordered max(0, 1 - (f_h - f_l))^2 + sum_similar (f_i - f_j)^2)
  double value(const Vector& f) const {
    double sum = 0.0;
    for (const auto& p : pairs_.ordered) {
      const double slack = 1.0 - (f[p.higher] - f[p.lower]);
      if (slack > 0.0) sum += slack * slack;
    }
    for (const auto& p : pairs_.similar) {
      const double gap = f[p.higher] - f[p.lower];
      sum += gap * gap;
    }
    return C_ * sum;
  }

  // g with d loss / d f = 2C g, and the active pairs (ordered pairs with positive
  // slack, then all similar pairs): the loss's Hessian in f is 2C times their Laplacian.
  void linearize(const Vector& f, Vector& g, std::vector<RankPair>& active) const {
    g.setZero(f.size());
    active.clear();
    for (const auto& p : pairs_.ordered) {
      const double slack = 1.0 - (f[p.higher] - f[p.lower]);
      if (slack <= 0.0) continue;
      active.push_back(p);
      g[p.higher] -= slack;
      g[p.lower] += slack;
    }
    for (const auto& p : pairs_.similar) {
      const double gap = f[p.higher] - f[p.lower];
      g[p.higher] += gap;
      g[p.lower] -= gap;
      active.push_back(p);
    }
  }

  // Exact minimiser over t of the objective along w + t d, given f = X w, fd = X d,
  // wd = w.d, dd = d.d, ww = w.w. The objective is a convex piecewise quadratic in t,
  // so Newton's method on t ends on the exact minimum after a few steps (Chapelle 2007).
  double line_search(const Vector& f, const Vector& fd, double ww, double wd, double dd) const {
    const std::size_t m = pairs_.ordered.size();
    std::vector<double> slack(m), rate(m);
    for (std::size_t k = 0; k < m; ++k) {
      const auto& p = pairs_.ordered[k];
      slack[k] = 1.0 - (f[p.higher] - f[p.lower]);
      rate[k] = fd[p.higher] - fd[p.lower];
    }
    double sim_a = 0.0, sim_b = 0.0, sim_c = 0.0;
    for (const auto& p : pairs_.similar) {
      const double gap = f[p.higher] - f[p.lower], gap_rate = fd[p.higher] - fd[p.lower];
      sim_a += gap_rate * gap_rate;
      sim_b += gap * gap_rate;
      sim_c += gap * gap;
    }
    auto objective = [&](double t) {
      double sum = 0.0;
      for (std::size_t k = 0; k < m; ++k) {
        const double s = slack[k] - t * rate[k];
        if (s > 0.0) sum += s * s;
      }
      return 0.5 * (ww + 2.0 * t * wd + t * t * dd) + C_ * (sum + sim_c + 2.0 * t * sim_b + t * t * sim_a);
    };
    auto derivatives = [&](double t, double& first, double& second) {
      double g = 0.0, h = 0.0;
      for (std::size_t k = 0; k < m; ++k) {
        const double s = slack[k] - t * rate[k];
        if (s > 0.0) {
          g -= s * rate[k];
          h += rate[k] * rate[k];
        }
      }
      first = wd + t * dd + 2.0 * C_ * (sim_b + t * sim_a + g);
      second = dd + 2.0 * C_ * (sim_a + h);
    };

    double t = 0.0, first = 0.0, second = 0.0;
    derivatives(0.0, first, second);
    const double start_slope = std::abs(first);
    for (int step = 0; step < 100 && second > 0.0; ++step) {
      t -= first / second;
      derivatives(t, first, second);
      if (std::abs(first) <= 1e-12 * start_slope) break;
    }
    // Guard against rounding: never accept a step that does not decrease the objective.
    const double start = objective(0.0);
    while (t > 1e-16 && !(objective(t) < start)) t *= 0.5;
    return t > 1e-16 ? t : 0.0;
  }

 private:
  const PairSet& pairs_;
  double C_;
};

// r = L u, with L the Laplacian of `pairs` (sum over pairs of (e_i - e_j)(e_i - e_j)^T).
void apply_laplacian(const std::vector<RankPair>& pairs, const Vector& u, Vector& r) {
  r.setZero(u.size());
  for (const auto& p : pairs) {
    const double gap = u[p.higher] - u[p.lower];
    r[p.higher] += gap;
    r[p.lower] -= gap;
  }
}

SparseMatrix laplacian(const std::vector<RankPair>& pairs, Eigen::Index n) {
  std::vector<Eigen::Triplet<double>> entries;
  entries.reserve(4 * pairs.size());
  for (const auto& p : pairs) {
    entries.emplace_back(p.higher, p.higher, 1.0);
    entries.emplace_back(p.lower, p.lower, 1.0);
    entries.emplace_back(p.higher, p.lower, -1.0);
    entries.emplace_back(p.lower, p.higher, -1.0);
  }
  SparseMatrix L(n, n);
  L.setFromTriplets(entries.begin(), entries.end());  // sums the repeated diagonal entries
  return L;
}

// Newton steps are found in one of two spaces: on w directly (d <= n), or, when d > n,
// on coefficients a with w = X^T a (w stays in the row space of X), through the n x n
// Gram matrix K = X X^T: the Hessian acts on coefficients as a -> a + 2C L K a. In
// either space the step is solved exactly (a factorization) or by preconditioned CG.
struct Strategy {
  bool gram = false;
  bool iterative = false;
};

// The cheapest strategy for this size, from rough operation counts for a whole run
// (about 5 exact Newton steps, or 60 preconditioned CG steps in all).
Strategy choose_strategy(double n, double d, double pairs, RankSvmTrainer::Solver solver) {
  const double primal_exact = 5.0 * ((n + 2.0 * pairs) * d + n * d * d + d * d * d / 3.0);
  const double gram_exact = n * n * d / 2.0 + 5.0 * (5.0 / 3.0 * n * n * n + (n + 2.0 * pairs) * n);
  const bool gram_space = d > n;
  const double iterative = gram_space ? n * n * d / 2.0 + n * n * n / 3.0 + 60.0 * (3.0 * n * n + 4.0 * pairs)
                                      : n * d * d / 2.0 + d * d * d / 3.0 + 60.0 * (4.0 * n * d + 4.0 * pairs + 2.0 * d * d);
  const Strategy exact{gram_exact < primal_exact, false};
  switch (solver) {
    case RankSvmTrainer::Solver::Exact: return exact;
    case RankSvmTrainer::Solver::ConjugateGradients: return Strategy{gram_space, true};
    case RankSvmTrainer::Solver::Automatic: break;
  }
  return std::min(primal_exact, gram_exact) <= iterative ? exact : Strategy{gram_space, true};
}

// Preconditioner for the Newton systems: the Hessian with L replaced by the Laplacian of
// the complete graph scaled to the pairs' mean degree, I + beta Xc^T Xc (Xc = centred
// X). It captures the scales and correlations of the features, which is what slows
// plain CG down (e.g. on PCA components). Factorized once per training run: the d x d
// matrix in w space; in coefficient space, by the Woodbury identity,
// M^-1 X^T r = X^T (r - beta J S^-1 J K r) with J the centring and S = I + beta J K J.
class CentredPreconditioner {
 public:
  // w space
  CentredPreconditioner(const Matrix& X, double beta) : beta_(beta) {
    const Matrix centred = X.rowwise() - X.colwise().mean();
    Matrix S = Matrix::Identity(X.cols(), X.cols());
    S.selfadjointView<Eigen::Lower>().rankUpdate(centred.transpose(), beta);
    cholesky_.compute(S);  // reads the lower triangle
  }
  // coefficient space, from the Gram matrix
  CentredPreconditioner(double beta, const Matrix& K) : beta_(beta), gram_(true) {
    const Vector row_means = K.rowwise().mean();
    Matrix S = (K.rowwise() - row_means.transpose()).colwise() - row_means;
    S.array() += row_means.mean();  // S = J K J
    S *= beta;
    S.diagonal().array() += 1.0;
    cholesky_.compute(S);
  }

  // r is a gradient in w space, or a coefficient vector with Kr = K r.
  Vector apply(const Vector& r, const Vector& Kr) const {
    if (!gram_) return cholesky_.solve(r);
    const Vector inner = cholesky_.solve(Vector(Kr.array() - Kr.mean()));
    return r - beta_ * Vector(inner.array() - inner.mean());
  }

 private:
  double beta_;
  bool gram_ = false;
  Eigen::LLT<Matrix> cholesky_;
};

// Preconditioned conjugate gradients for the Newton system H s = b, on Hessian-vector
// products (hand-written: Eigen's CG needs a sparse or wrapped operator type, more code
// than the loop). In coefficient space (K given) inner products are taken in the
// metric K, i.e. between the w-space vectors X^T a. Stops at relative residual
// `tolerance`; returns the number of CG steps.
int conjugate_gradients(const Matrix& X, const Matrix* K, const std::vector<RankPair>& active, double C,
                        const CentredPreconditioner& preconditioner, const Vector& b, double tolerance,
                        int max_steps, Vector& s) {
  const Eigen::Index n = X.rows();
  auto metric = [&](const Vector& v) { return K ? Vector(*K * v) : v; };  // K v, or v in w space
  Vector scores(n), Lscores(n), Hp;
  // Hessian-vector product: p + 2C X^T L X p (w space) or p + 2C L K p (coefficients).
  auto hessian_times = [&](const Vector& p, const Vector& Kp) {
    scores.noalias() = K ? Kp : Vector(X * p);
    apply_laplacian(active, scores, Lscores);
    if (K) return Vector(p + (2.0 * C) * Lscores);
    return Vector(p + (2.0 * C) * (X.transpose() * Lscores));
  };
  s.setZero(b.size());
  Vector r = b, Kr = metric(r);
  Vector z = preconditioner.apply(r, Kr), p = z;
  double rz = Kr.dot(z);
  const double stop = tolerance * tolerance * Kr.dot(r);
  int step = 0;
  while (step < max_steps) {
    const Vector Kp = metric(p);
    Hp = hessian_times(p, Kp);
    const double pHp = Kp.dot(Hp);
    if (!(pHp > 0.0)) break;  // rounding only: H is positive definite
    const double alpha = rz / pHp;
    s += alpha * p;
    r -= alpha * Hp;
    Kr = metric(r);
    ++step;
    if (Kr.dot(r) <= stop) break;
    z = preconditioner.apply(r, Kr);
    const double rz_next = Kr.dot(z);
    p = z + (rz_next / rz) * p;
    rz = rz_next;
  }
  return step;
}

void validate(const Matrix& X, const PairSet& pairs, double C) {
  if (!(C > 0.0) || !std::isfinite(C)) throw InvalidArgument("RankSvmTrainer: C must be positive and finite");
  if (pairs.size() == 0) throw InvalidArgument("RankSvmTrainer: empty pair set");
  if (X.rows() == 0 || X.cols() == 0) throw InvalidArgument("RankSvmTrainer: empty sample matrix");
  if (!X.allFinite()) throw InvalidArgument("RankSvmTrainer: non-finite sample values");
  const auto n = static_cast<int>(X.rows());
  auto check = [n](const std::vector<RankPair>& list, const char* kind) {
    for (const auto& p : list)
      if (p.higher < 0 || p.lower < 0 || p.higher >= n || p.lower >= n)
        throw InvalidArgument(std::string("RankSvmTrainer: ") + kind + " pair (" + std::to_string(p.higher) +
                              ", " + std::to_string(p.lower) + ") indexes outside the " +
                              std::to_string(n) + " samples");
  };
  check(pairs.ordered, "ordered");
  check(pairs.similar, "similar");
}

// Mean and standard deviation of the scores of the samples that appear in a pair.
void set_score_statistics(const Vector& scores, const PairSet& pairs, LinearRanker& ranker) {
  std::vector<char> used(static_cast<std::size_t>(scores.size()), 0);
  for (const auto* list : {&pairs.ordered, &pairs.similar})
    for (const auto& p : *list) used[p.higher] = used[p.lower] = 1;
  double sum = 0.0, sum_sq = 0.0, count = 0.0;
  for (Eigen::Index i = 0; i < scores.size(); ++i)
    if (used[i]) {
      sum += scores[i];
      count += 1.0;
    }
  const double mean = sum / count;
  for (Eigen::Index i = 0; i < scores.size(); ++i)
    if (used[i]) sum_sq += (scores[i] - mean) * (scores[i] - mean);
  const double std_dev = count > 1.0 ? std::sqrt(sum_sq / (count - 1.0)) : 0.0;
  ranker.score_mean = mean;
  // Floor: a ranker that scores all training samples alike still gets finite z-scores.
  ranker.score_std = std::max(std_dev, 1e-12);
}

}  // namespace

LinearRanker RankSvmTrainer::train(const Matrix& X, const PairSet& pairs, RankSvmReport* report) const {
  validate(X, pairs, C);
  const Eigen::Index n = X.rows(), d = X.cols();
  const PairLoss loss(pairs, C);
  const Strategy strategy =
      choose_strategy(static_cast<double>(n), static_cast<double>(d), static_cast<double>(pairs.size()), solver);

  Matrix K;
  if (strategy.gram) {
    K.setZero(n, n);
    K.selfadjointView<Eigen::Lower>().rankUpdate(X);
    K = K.selfadjointView<Eigen::Lower>();
  }
  // w, or the coefficients a of w = X^T a; f = X w are the training scores.
  Vector coefficients = Vector::Zero(strategy.gram ? n : d);
  Vector f = Vector::Zero(n), g(n), fd(n), step;
  double ww = 0.0, first_gradient_norm = 0.0;
  std::vector<RankPair> active, previous_active;
  std::unique_ptr<CentredPreconditioner> preconditioner;

  RankSvmReport local;
  RankSvmReport& out = report ? *report : local;
  out = RankSvmReport{};
  double objective = 0.5 * ww + loss.value(f);
  out.objective.push_back(objective);

  double last_step = 0.0;
  for (int iteration = 0; iteration < max_iterations; ++iteration) {
    loss.linearize(f, g, active);
    // The last full exact Newton step minimised the quadratic of its active set; if the
    // set did not change, that is the optimum.
    if (!strategy.iterative && iteration > 0 && std::abs(last_step - 1.0) < 1e-9 && active == previous_active) {
      out.converged = true;
      break;
    }
    // The gradient: w + 2C X^T g, or as coefficients a + 2C g.
    const Vector gradient = strategy.gram ? Vector(coefficients + (2.0 * C) * g)
                                          : Vector(coefficients + (2.0 * C) * (X.transpose() * g));
    if (!strategy.iterative) {
      if (strategy.gram) {  // (I + 2C L K) delta = -gradient
        Matrix M = (2.0 * C) * (laplacian(active, n) * K);
        M.diagonal().array() += 1.0;
        step = M.partialPivLu().solve(-gradient);
      } else {  // (I + 2C X^T L X) delta = -gradient
        Matrix H(d, d);
        const Matrix LX = laplacian(active, n) * X;
        H.noalias() = (2.0 * C) * (X.transpose() * LX);
        H.diagonal().array() += 1.0;
        Eigen::LLT<Matrix> cholesky(H);
        if (cholesky.info() == Eigen::Success)
          step = cholesky.solve(-gradient);
        else  // rounding made the (positive definite) Hessian look indefinite
          step = H.ldlt().solve(-gradient);
      }
    } else {
      // Truncated Newton: solve only as accurately as the gradient is small (forcing
      // term sqrt(|g| / |g0|), capped at 0.1), for superlinear convergence.
      const double gradient_norm =
          std::sqrt(strategy.gram ? std::max(0.0, gradient.dot(K * gradient)) : gradient.squaredNorm());
      if (iteration == 0) first_gradient_norm = gradient_norm;
      if (gradient_norm <= 1e-14 * first_gradient_norm) {
        out.converged = true;
        break;
      }
      const double forcing = std::min(0.1, std::sqrt(gradient_norm / first_gradient_norm));
      if (!preconditioner) {  // scaled to the mean degree of the first (largest) active set
        const double beta = 2.0 * C * 2.0 * static_cast<double>(active.size()) / static_cast<double>(n);
        preconditioner = strategy.gram ? std::make_unique<CentredPreconditioner>(beta, K)
                                       : std::make_unique<CentredPreconditioner>(X, beta);
      }
      const int max_steps = static_cast<int>(std::max<Eigen::Index>(50, std::min<Eigen::Index>(2 * d, 1000)));
      out.cg_iterations += conjugate_gradients(X, strategy.gram ? &K : nullptr, active, C, *preconditioner,
                                               -gradient, forcing, max_steps, step);
    }
    // Scores along the step and the inner products the line search needs.
    double wd = 0.0, dd = 0.0;
    if (strategy.gram) {
      fd.noalias() = K * step;
      wd = coefficients.dot(fd);
      dd = step.dot(fd);
    } else {
      fd.noalias() = X * step;
      wd = coefficients.dot(step);
      dd = step.squaredNorm();
    }
    const double t = loss.line_search(f, fd, ww, wd, dd);
    const Vector next_coefficients = coefficients + t * step, next_f = f + t * fd;
    const double next_ww = strategy.gram ? next_coefficients.dot(next_f) : next_coefficients.squaredNorm();
    const double next = 0.5 * next_ww + loss.value(next_f);
    if (!(next <= objective)) {  // only rounding at the optimum: keep the better point
      out.converged = true;
      break;
    }
    coefficients = next_coefficients;
    f = next_f;
    ww = next_ww;
    out.iterations = iteration + 1;
    out.objective.push_back(next);
    const bool stalled = objective - next <= tolerance * std::abs(objective);
    objective = next;
    if (stalled || t == 0.0) {
      out.converged = true;
      break;
    }
    last_step = t;
    previous_active.swap(active);
  }

  LinearRanker ranker;
  ranker.weights = strategy.gram ? Vector(X.transpose() * coefficients) : coefficients;
  set_score_statistics(X * ranker.weights, pairs, ranker);
  return ranker;
}

}  // namespace emotune
