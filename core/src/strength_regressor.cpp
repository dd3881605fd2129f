#include "emotune/core/strength_regressor.h"

#include <cmath>
#include <string>
#include <utility>

#include "unit_uniform.h"

namespace emotune {
namespace {

// Standard deviation with a floor: a constant column standardizes to 0, not to NaN.
double floored_std(double std_dev, double mean) {
  return std_dev > 1e-12 * (1.0 + std::abs(mean)) ? std_dev : 1.0;
}

struct Standardized {
  Vector z;  // N
  Matrix Y;  // N x D
};

void validate(const Vector& s, const Matrix& Y, Eigen::Index min_samples, const char* who) {
  if (s.size() < min_samples)
    throw InvalidArgument(std::string(who) + ": need at least " + std::to_string(min_samples) +
                          " samples, got " + std::to_string(s.size()));
  if (Y.rows() != s.size())
    throw InvalidArgument(std::string(who) + ": " + std::to_string(s.size()) + " strengths but " +
                          std::to_string(Y.rows()) + " feature rows");
  if (Y.cols() < 1) throw InvalidArgument(std::string(who) + ": features have no columns");
  if (!s.allFinite() || !Y.allFinite()) throw InvalidArgument(std::string(who) + ": non-finite data");
}

// Fills the standardization fields of g and returns the standardized data.
Standardized standardize(const Vector& s, const Matrix& Y, StrengthRegressor& g) {
  const double n = static_cast<double>(s.size());
  const double denominator = n > 1.0 ? n - 1.0 : 1.0;
  g.input_mean = s.mean();
  g.input_std = floored_std(std::sqrt((s.array() - g.input_mean).square().sum() / denominator), g.input_mean);
  g.s_min = s.minCoeff();
  g.s_max = s.maxCoeff();
  g.output_mean = Y.colwise().mean().transpose();
  g.output_std.resize(Y.cols());
  for (Eigen::Index j = 0; j < Y.cols(); ++j)
    g.output_std[j] = floored_std(std::sqrt((Y.col(j).array() - g.output_mean[j]).square().sum() / denominator),
                                  g.output_mean[j]);
  Standardized out;
  out.z = (s.array() - g.input_mean) / g.input_std;
  out.Y = (Y.rowwise() - g.output_mean.transpose()).array().rowwise() / g.output_std.transpose().array();
  return out;
}

// The network's output and its derivative in standardized units at standardized input z.
void standardized_output(const StrengthRegressor& g, double z, Vector* value, Vector* slope) {
  if (g.kind == StrengthRegressor::Kind::Linear) {
    if (value) *value = g.b2 + g.W2.col(0) * z;
    if (slope) *slope = g.W2.col(0);
    return;
  }
  const Vector hidden = (g.W1 * z + g.b1).array().tanh();
  if (value) *value = g.W2 * hidden + g.b2;
  if (slope) *slope = g.W2 * (g.W1.array() * (1.0 - hidden.array().square())).matrix();
}

// --- Levenberg-Marquardt for the 1 -> H -> D network -------------------------------
// Parameters: hidden block theta_h = (W1_k, b1_k) for each unit k (2H values), and per
// output j the block (W2_j., b2_j) (H + 1 values). The Jacobian of output j's residuals
// with respect to its own block is [h 1] for every j, so J^T J has D identical
// (H+1) x (H+1) diagonal blocks A, a 2H x 2H hidden block, and cross blocks
// B_j = diag(W2_j (x) [1 1]) T with one shared T. Eliminating the output blocks
// (Schur complement) leaves a 2H x 2H system: each step is exact and costs O(N H (H + D)).
class MlpProblem {
 public:
  MlpProblem(const Vector& z, const Matrix& Y, double weight_decay)
      : z_(z), Y_(Y), decay_(weight_decay) {}

  // The network's hidden activations and residuals on the training data. Kept in
  // reused buffers: N x D temporaries at every evaluation cost more in page faults
  // than in arithmetic.
  struct Forward {
    Matrix hidden, residual;
    double sse = 0.0;
  };

  void forward(const StrengthRegressor& g, Forward& out) const {
    out.hidden.noalias() = z_ * g.W1.transpose();
    out.hidden.rowwise() += g.b1.transpose();
    out.hidden = out.hidden.array().tanh();
    out.residual.noalias() = out.hidden * g.W2.transpose();
    out.residual.rowwise() += g.b2.transpose();
    out.residual -= Y_;
    out.sse = out.residual.squaredNorm();
  }

  // 1/2 (sum of squared residuals + decay |theta|^2), given forward(g).
  double objective(const StrengthRegressor& g, const Forward& at) const {
    return 0.5 * (at.sse + decay_ * parameter_norm2(g));
  }

  // Builds the blocks of J^T J and the gradient J^T e + decay theta at g, given forward(g).
  void linearize(const StrengthRegressor& g, const Forward& at) {
    const Eigen::Index N = z_.size(), H = g.W1.size();
    const Matrix& hidden = at.hidden;
    const Matrix& residual = at.residual;
    Matrix with_bias(N, H + 1);  // [h 1]
    with_bias << hidden, Vector::Ones(N);
    // P(n, 2k + a) = (1 - h_nk^2) * [z_n, 1]_a: the hidden Jacobian before the W2 factor.
    Matrix P(N, 2 * H);
    for (Eigen::Index k = 0; k < H; ++k) {
      const Vector slope = 1.0 - hidden.col(k).array().square();
      P.col(2 * k) = slope.cwiseProduct(z_);
      P.col(2 * k + 1) = slope;
    }
    // W2 with each column doubled, to match the (W1_k, b1_k) layout.
    W2x_.resize(g.W2.rows(), 2 * H);
    for (Eigen::Index k = 0; k < H; ++k) W2x_.col(2 * k) = W2x_.col(2 * k + 1) = g.W2.col(k);
    Gx_.noalias() = W2x_.transpose() * W2x_;  // sum_j w_j w_j^T

    A_.noalias() = with_bias.transpose() * with_bias;
    T_.noalias() = P.transpose() * with_bias;
    hidden_block_ = (P.transpose() * P).cwiseProduct(Gx_);
    output_gradient_.noalias() = with_bias.transpose() * residual;  // (H+1) x D
    const Matrix residual_w2 = residual * g.W2;                     // N x H
    hidden_gradient_.resize(2 * H);
    for (Eigen::Index k = 0; k < H; ++k) {
      hidden_gradient_[2 * k] = P.col(2 * k).dot(residual_w2.col(k));
      hidden_gradient_[2 * k + 1] = P.col(2 * k + 1).dot(residual_w2.col(k));
    }
    // Weight decay adds decay * theta to the gradient (and decay * I to the matrix, in step()).
    for (Eigen::Index k = 0; k < H; ++k) {
      hidden_gradient_[2 * k] += decay_ * g.W1[k];
      hidden_gradient_[2 * k + 1] += decay_ * g.b1[k];
    }
    output_gradient_.topRows(H) += decay_ * g.W2.transpose();
    output_gradient_.row(H) += decay_ * g.b2.transpose();
  }

  double gradient_norm() const {
    return std::sqrt(hidden_gradient_.squaredNorm() + output_gradient_.squaredNorm());
  }

  // The network after the LM step (J^T J + (mu + decay) I) delta = -gradient from g.
  StrengthRegressor step(const StrengthRegressor& g, double mu) const {
    const Eigen::Index H = g.W1.size();
    const double damping = mu + decay_;
    Matrix A = A_;
    A.diagonal().array() += damping;
    const Eigen::LLT<Matrix> A_solver(A);
    const Matrix A_inv_Tt = A_solver.solve(T_.transpose());          // (H+1) x 2H
    const Matrix A_inv_gradient = A_solver.solve(output_gradient_);  // (H+1) x D
    // Schur complement S = C_hh + damping I - sum_j B_j A^-1 B_j^T
    Matrix S = hidden_block_ - (T_ * A_inv_Tt).cwiseProduct(Gx_);
    S.diagonal().array() += damping;
    const Matrix R = T_ * A_inv_gradient;  // 2H x D
    const Vector rhs = -hidden_gradient_ + R.cwiseProduct(W2x_.transpose()).rowwise().sum();
    const Vector delta_hidden = S.ldlt().solve(rhs);
    // delta_o_j = A^-1 (-g_o_j - B_j^T delta_h), all j at once.
    const Matrix scaled = W2x_.transpose().array().colwise() * delta_hidden.array();  // 2H x D
    const Matrix delta_output = -A_inv_gradient - A_inv_Tt * scaled;

    StrengthRegressor next = g;
    for (Eigen::Index k = 0; k < H; ++k) {
      next.W1[k] += delta_hidden[2 * k];
      next.b1[k] += delta_hidden[2 * k + 1];
    }
    next.W2 += delta_output.topRows(H).transpose();
    next.b2 += delta_output.row(H).transpose();
    return next;
  }

 private:
  static double parameter_norm2(const StrengthRegressor& g) {
    return g.W1.squaredNorm() + g.b1.squaredNorm() + g.W2.squaredNorm() + g.b2.squaredNorm();
  }

  const Vector& z_;
  const Matrix& Y_;
  double decay_;
  Matrix A_, T_, hidden_block_, output_gradient_, W2x_, Gx_;
  Vector hidden_gradient_;
};

// Initial weights: hidden units with Nguyen-Widrow slopes (0.7 H per input range) and
// centres spread evenly over the standardized input range, random signs and small
// random output weights from `seed`.
void initialize(StrengthRegressor& g, const Vector& z, int H, Eigen::Index D, std::uint64_t seed) {
  std::mt19937_64 rng(seed);
  const double low = z.minCoeff(), high = z.maxCoeff();
  const double width = high > low ? high - low : 2.0;
  const double slope = 0.7 * H * 2.0 / width;
  g.W1.resize(H);
  g.b1.resize(H);
  for (int k = 0; k < H; ++k) {
    const double centre = low + (k + 0.5) / H * width;
    g.W1[k] = detail::unit_uniform(rng) < 0.5 ? -slope : slope;
    g.b1[k] = -g.W1[k] * centre;
  }
  g.W2.resize(D, H);
  for (Eigen::Index j = 0; j < D; ++j)
    for (int k = 0; k < H; ++k) g.W2(j, k) = (detail::unit_uniform(rng) - 0.5) / std::sqrt(static_cast<double>(H));
  g.b2 = Vector::Zero(D);
}

}  // namespace

Vector StrengthRegressor::predict(double s) const {
  if (!std::isfinite(s)) throw InvalidArgument("StrengthRegressor::predict: non-finite strength");
  auto standardize_input = [&](double v) { return (v - input_mean) / input_std; };
  Vector out;
  if (s < s_min || s > s_max) {
    const double end = s < s_min ? s_min : s_max;
    Vector slope;
    standardized_output(*this, standardize_input(end), &out, &slope);
    out += slope * (standardize_input(s) - standardize_input(end));
  } else {
    standardized_output(*this, standardize_input(s), &out, nullptr);
  }
  return output_mean + out.cwiseProduct(output_std);
}

Matrix StrengthRegressor::predict(const Vector& s) const {
  Matrix out(s.size(), output_dimension());
  for (Eigen::Index i = 0; i < s.size(); ++i) out.row(i) = predict(s[i]).transpose();
  return out;
}

StrengthRegressor MlpRegressorTrainer::train(const Vector& s, const Matrix& Y, RegressorReport* report) const {
  validate(s, Y, 2, "MlpRegressorTrainer");
  if (hidden_units < 1) throw InvalidArgument("MlpRegressorTrainer: hidden_units must be at least 1");
  if (!(initial_mu > 0.0) || !(weight_decay >= 0.0))
    throw InvalidArgument("MlpRegressorTrainer: initial_mu must be positive and weight_decay non-negative");

  StrengthRegressor g;
  g.kind = StrengthRegressor::Kind::Mlp;
  const Standardized data = standardize(s, Y, g);
  initialize(g, data.z, hidden_units, Y.cols(), seed);

  RegressorReport local;
  RegressorReport& out = report ? *report : local;
  out = RegressorReport{};
  const double count = static_cast<double>(Y.size());
  MlpProblem problem(data.z, data.Y, weight_decay);
  MlpProblem::Forward current, trial;
  problem.forward(g, current);
  double objective = problem.objective(g, current);
  // MATLAB trainlm's damping schedule: x0.1 after an accepted step, x10 after a rejected one.
  constexpr double kMuDecrease = 0.1, kMuIncrease = 10.0, kMuMax = 1e10;
  double mu = initial_mu;
  for (int iteration = 0; iteration < max_iterations; ++iteration) {
    problem.linearize(g, current);
    if (problem.gradient_norm() / count < min_gradient) break;
    bool accepted = false;
    while (mu <= kMuMax) {
      StrengthRegressor candidate = problem.step(g, mu);
      problem.forward(candidate, trial);
      const double candidate_objective = problem.objective(candidate, trial);
      if (std::isfinite(candidate_objective) && candidate_objective < objective) {
        g = std::move(candidate);
        std::swap(current, trial);
        objective = candidate_objective;
        mu *= kMuDecrease;
        accepted = true;
        break;
      }
      mu *= kMuIncrease;
    }
    if (!accepted) break;
    out.iterations = iteration + 1;
    out.mse.push_back(current.sse / count);
  }
  out.final_mse = current.sse / count;
  return g;
}

StrengthRegressor LinearRegressorTrainer::train(const Vector& s, const Matrix& Y) const {
  validate(s, Y, 1, "LinearRegressorTrainer");
  if (!(ridge >= 0.0)) throw InvalidArgument("LinearRegressorTrainer: ridge must be non-negative");
  StrengthRegressor g;
  g.kind = StrengthRegressor::Kind::Linear;
  const Standardized data = standardize(s, Y, g);
  // Centred input and outputs: the intercept is 0 and each slope is a 1-D ridge fit.
  const double zz = data.z.squaredNorm() + ridge;
  g.W2 = zz > 0.0 ? Matrix(data.Y.transpose() * data.z / zz) : Matrix::Zero(Y.cols(), 1);
  g.b2 = Vector::Zero(Y.cols());
  return g;
}

StrengthRegressor train_strength_regressor(const Vector& s, const Matrix& Y, const MlpRegressorTrainer& mlp,
                                           int min_samples_for_mlp) {
  if (s.size() >= min_samples_for_mlp) return mlp.train(s, Y);
  return LinearRegressorTrainer{}.train(s, Y);
}

}  // namespace emotune
