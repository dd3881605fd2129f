#include "emotune/core/rank_svm.h"

#include <Eigen/SparseCore>
#include <cmath>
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

  // g with d loss / d f = 2C g, and the Laplacian of the active pairs (ordered pairs with
  // positive slack, all similar pairs), so that the Hessian of the loss in f is 2C L.
  // Returns the number of active ordered pairs; `active` marks them.
  std::size_t linearize(const Vector& f, Vector& g, SparseMatrix& L, std::vector<char>& active) const {
    const Eigen::Index n = f.size();
    g.setZero(n);
    active.assign(pairs_.ordered.size(), 0);
    std::vector<Eigen::Triplet<double>> entries;
    entries.reserve(4 * pairs_.size());
    auto add_pair = [&](int i, int j) {
      entries.emplace_back(i, i, 1.0);
      entries.emplace_back(j, j, 1.0);
      entries.emplace_back(i, j, -1.0);
      entries.emplace_back(j, i, -1.0);
    };
    std::size_t count = 0;
    for (std::size_t k = 0; k < pairs_.ordered.size(); ++k) {
      const auto& p = pairs_.ordered[k];
      const double slack = 1.0 - (f[p.higher] - f[p.lower]);
      if (slack <= 0.0) continue;
      active[k] = 1;
      ++count;
      g[p.higher] -= slack;
      g[p.lower] += slack;
      add_pair(p.higher, p.lower);
    }
    for (const auto& p : pairs_.similar) {
      const double gap = f[p.higher] - f[p.lower];
      g[p.higher] += gap;
      g[p.lower] -= gap;
      add_pair(p.higher, p.lower);
    }
    L.resize(n, n);
    L.setFromTriplets(entries.begin(), entries.end());  // sums the repeated diagonal entries
    return count;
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

  // With more features than samples, w stays in the row space of X (w = X^T alpha),
  // so Newton runs on alpha with the n x n Gram matrix K = X X^T; otherwise on w with
  // the d x d Hessian. Both steps are exact and neither forms the pair differences.
  const bool dual = d > n;
  Matrix K;
  if (dual) {
    K.setZero(n, n);
    K.selfadjointView<Eigen::Lower>().rankUpdate(X);
    K = K.selfadjointView<Eigen::Lower>();
  }
  Vector w = Vector::Zero(d), alpha = Vector::Zero(dual ? n : 0);
  Vector f = Vector::Zero(n), g(n), fd(n);
  double ww = 0.0;
  SparseMatrix L;
  std::vector<char> active, previous_active;

  RankSvmReport local;
  RankSvmReport& out = report ? *report : local;
  out = RankSvmReport{};
  double objective = 0.5 * ww + loss.value(f);
  out.objective.push_back(objective);

  double last_step = 0.0;
  for (int iteration = 0; iteration < max_iterations; ++iteration) {
    loss.linearize(f, g, L, active);
    // The last full Newton step minimised the quadratic of its active set exactly; if
    // the set did not change, that is the optimum.
    if (iteration > 0 && std::abs(last_step - 1.0) < 1e-9 && active == previous_active) {
      out.converged = true;
      break;
    }
    double wd = 0.0, dd = 0.0;
    Vector step;
    if (dual) {
      // (I + 2C L K) delta = -(alpha + 2C g) gives the Newton direction d = X^T delta.
      Matrix M = (2.0 * C) * (L * K);
      M.diagonal().array() += 1.0;
      step = M.partialPivLu().solve(-(alpha + (2.0 * C) * g));
      fd.noalias() = K * step;
      wd = alpha.dot(fd);
      dd = step.dot(fd);
    } else {
      // (I + 2C X^T L X) d = -(w + 2C X^T g)
      Matrix H(d, d);
      const Matrix LX = L * X;
      H.noalias() = (2.0 * C) * (X.transpose() * LX);
      H.diagonal().array() += 1.0;
      const Vector gradient = w + (2.0 * C) * (X.transpose() * g);
      Eigen::LLT<Matrix> cholesky(H);
      if (cholesky.info() == Eigen::Success)
        step = cholesky.solve(-gradient);
      else  // rounding made the (positive definite) Hessian look indefinite
        step = H.ldlt().solve(-gradient);
      fd.noalias() = X * step;
      wd = w.dot(step);
      dd = step.squaredNorm();
    }
    const double t = loss.line_search(f, fd, ww, wd, dd);
    if (dual)
      alpha += t * step;
    else
      w += t * step;
    f += t * fd;
    ww = dual ? alpha.dot(f) : w.squaredNorm();
    const double next = 0.5 * ww + loss.value(f);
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
  ranker.weights = dual ? Vector(X.transpose() * alpha) : w;
  set_score_statistics(X * ranker.weights, pairs, ranker);
  return ranker;
}

}  // namespace emotune
