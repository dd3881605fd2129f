#pragma once
// Strength regressors: scalar strength s -> feature vector f(s) in R^D.
// Trainers hold settings; train() returns a StrengthRegressor value.
//
// Thread safety: all types here are plain values, cheap to copy (the regressor holds
// O(D H) numbers); const methods may be called from many threads at once.
#include <cstdint>
#include <vector>

#include "emotune/core/types.h"

namespace emotune {

// A learned map from strength to features. Two kinds share one value type so a model
// file holds either:
//  - Mlp:    f(s) = W2 tanh(W1 z + b1) + b2 on standardized input z and output
//            (one hidden tanh layer, the paper's network).
//  - Linear: f(s) = a + b z (ridge; the fallback for tiny data sets), also on
//            standardized input and output.
// Standardization uses the sample standard deviation; a constant input or feature
// column gets std 1 (it standardizes to 0).
// Outside the training range [s_min, s_max] the map continues linearly with the
// slope it has at the nearest end (linear tails), so extrapolation never saturates
// or oscillates; inside, it is the fitted function.
struct StrengthRegressor {
  enum class Kind { Mlp, Linear };
  Kind kind = Kind::Linear;
  double input_mean = 0.0, input_std = 1.0;  // standardization of s
  Vector output_mean, output_std;            // D, standardization of the features
  double s_min = 0.0, s_max = 0.0;           // training range of s
  // Mlp: W1, b1 are H-vectors, W2 is D x H, b2 is D. Linear: b2 = a (D), W2 = b (D x 1).
  Vector W1, b1;
  Matrix W2;
  Vector b2;

  int output_dimension() const { return static_cast<int>(output_mean.size()); }
  // f(s), output_dimension() values. throws: InvalidArgument for a non-finite s.
  Vector predict(double s) const;
  // One row f(s[i]) per strength. throws: InvalidArgument if any s[i] is not finite.
  Matrix predict(const Vector& s) const;
};

struct RegressorReport {
  int iterations = 0;       // accepted LM steps
  double final_mse = 0.0;   // on standardized outputs
  std::vector<double> mse;  // after each accepted step
};

// The paper's regressor: one hidden tanh layer (default 10 units) trained with
// Levenberg-Marquardt (what MATLAB's trainlm does) on standardized data from a fixed
// seed. The output layer's Jacobian blocks are identical across outputs, so each LM step
// is solved exactly through a Schur complement over the hidden-layer parameters:
// cost O(N H^2 + N D H) a step, never a dense (params x params) system.
// Initial weights: Nguyen-Widrow slopes with centres spread over the input range,
// random signs and output weights from `seed`. Training stops after max_iterations
// accepted steps, when the gradient of the mean squared error falls below
// min_gradient, or when no damping up to mu = 1e10 reduces the error (as trainlm).
struct MlpRegressorTrainer {
  int hidden_units = 10;
  int max_iterations = 200;
  double min_gradient = 1e-7;
  double initial_mu = 1e-3;  // LM damping, adapted x10 / x0.1 as trainlm
  double weight_decay = 1e-6;  // tiny L2 on weights for a well-posed solve
  std::uint64_t seed = 1;
  // s: N strengths; Y: N x D features. ensures: kind == Mlp, s_min / s_max the range of
  // s; the same data and settings give the same regressor. throws: InvalidArgument on
  // N < 2, Y.rows() != N, D < 1, non-finite data, hidden_units < 1, initial_mu <= 0 or
  // weight_decay < 0.
  StrengthRegressor train(const Vector& s, const Matrix& Y, RegressorReport* report = nullptr) const;
};

// Ridge regression f(s) = a + b s, for data sets too small for the MLP. Needs N >= 1
// (one sample gives a constant map); ensures kind == Linear. throws: InvalidArgument on
// N < 1, Y.rows() != N, D < 1, non-finite data or ridge < 0.
struct LinearRegressorTrainer {
  double ridge = 1e-6;  // added to sum z^2 of the standardized strengths
  StrengthRegressor train(const Vector& s, const Matrix& Y) const;
};

// Picks the MLP when there are at least `min_samples_for_mlp` samples, else the linear fit
// (default settings). Throws what the chosen trainer throws.
StrengthRegressor train_strength_regressor(const Vector& s, const Matrix& Y,
                                           const MlpRegressorTrainer& mlp = {},
                                           int min_samples_for_mlp = 12);

}  // namespace emotune
