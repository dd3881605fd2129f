#include "emotune/motion/motion_evaluation.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <map>
#include <numeric>
#include <random>
#include <set>

#include "emotune/core/metrics.h"
#include "emotune/core/pairs.h"
#include "emotune/motion/dynamic_time_warping.h"
#include "emotune/motion/keyframes.h"
#include "emotune/motion/motion_decoder.h"
#include "emotune/motion/motion_features.h"
#include "emotune/motion/motion_response.h"
#include "ranker_trials.h"

namespace emotune::motion {

namespace {

std::vector<std::string> actions_of(const std::vector<Take>& takes, const EmotionScale& scale) {
  std::set<std::string> actions;
  for (const auto& t : takes)
    if (scale.level(t.style) >= 0) actions.insert(t.action);
  return {actions.begin(), actions.end()};
}

std::vector<int> of_action(const std::vector<Take>& takes, const std::vector<int>& idx, const std::string& action) {
  std::vector<int> out;
  for (int i : idx)
    if (takes[i].action == action) out.push_back(i);
  return out;
}

// True when every class of `scale` present for the action has at least 2 takes and
// there are at least two classes: the action can be split for held-out pairs.
bool splits(const std::vector<Take>& takes, const EmotionScale& scale, const std::string& action) {
  std::map<int, int> count;
  for (const auto& t : takes)
    if (t.action == action && scale.level(t.style) >= 0) ++count[scale.level(t.style)];
  if (count.size() < 2) return false;
  for (const auto& [level, n] : count)
    if (n < 2) return false;
  return true;
}

Matrix statistics_rows(const std::vector<Take>& takes, const std::vector<int>& idx) {
  Matrix X(static_cast<Eigen::Index>(idx.size()), takes[idx.at(0)].rotation_statistics.size());
  for (std::size_t k = 0; k < idx.size(); ++k) X.row(k) = takes[idx[k]].rotation_statistics.transpose();
  return X;
}

Trial baseline_trial(const std::vector<Take>& takes, const EmotionScale& scale, const std::vector<int>& train,
                     const std::vector<int>& test) {
  Trial t;
  const auto test_pairs = ordered_pairs(levels_of(takes, test, scale));
  t.pairs = static_cast<int>(test_pairs.size());
  if (test_pairs.empty() || train.empty() || takes[train[0]].rotation_statistics.size() == 0) return t;
  const Vector scores =
      ridge_scores(statistics_rows(takes, train), levels_of(takes, train, scale), statistics_rows(takes, test));
  t.accuracy = emotune::pairwise_accuracy(scores, test_pairs);
  return t;
}

RankingResult summarize(const std::string& action, const EmotionScale& scale, const std::string& method,
                        const std::string& features, double fraction, const std::vector<Trial>& trials) {
  RankingResult r{action, scale.name, method, features, "", fraction, 0.0, 1.0, 0, 0.0};
  int n = 0;
  for (const auto& t : trials) {
    if (std::isnan(t.accuracy)) continue;
    r.scaling = n == 0 || r.scaling == t.scaling ? t.scaling : "mixed";
    r.accuracy += t.accuracy;
    r.worst = std::min(r.worst, t.accuracy);
    r.train_seconds += t.seconds;
    r.test_pairs = t.pairs;
    ++n;
  }
  if (n == 0) return r.accuracy = NAN, r.worst = NAN, r;
  r.accuracy /= n;
  r.train_seconds /= n;
  return r;
}

std::string features_label(const MotionModelTrainer& t) {
  if (t.ranker_input == RankerInput::Statistics) return ranker_input_name(t.ranker_input);
  return std::string(ranker_input_name(t.ranker_input)) + ", " +
         (t.pca_components > 0 ? "PCA " + std::to_string(t.pca_components) : "no PCA");
}

}  // namespace

Vector ridge_scores(const Matrix& train, const std::vector<int>& train_levels, const Matrix& test, double ridge) {
  const Vector mean = train.colwise().mean().transpose();
  Vector scale = ((train.rowwise() - mean.transpose()).colwise().squaredNorm() / std::max<Eigen::Index>(train.rows(), 1))
                     .cwiseSqrt()
                     .transpose();
  scale = scale.unaryExpr([](double s) { return s > 1e-12 ? s : 1.0; });
  const Matrix Z = (train.rowwise() - mean.transpose()).array().rowwise() / scale.transpose().array();
  Vector y(train_levels.size());
  for (std::size_t i = 0; i < train_levels.size(); ++i) y[i] = train_levels[i];
  y.array() -= y.mean();
  // Dual form (n samples << d features): w = Z^T (Z Z^T + ridge I)^-1 y.
  const Matrix gram = Z * Z.transpose() + ridge * Matrix::Identity(Z.rows(), Z.rows());
  const Vector w = Z.transpose() * gram.ldlt().solve(y);
  const Matrix Zt = (test.rowwise() - mean.transpose()).array().rowwise() / scale.transpose().array();
  return Zt * w;
}

std::vector<RankingResult> heldout_ranking(const std::vector<Take>& takes, const std::vector<Matrix>& features,
                                           const EmotionScale& scale, const MotionModelTrainer& trainer,
                                           const RankingProtocol& protocol) {
  std::vector<RankingResult> results;
  std::vector<TakeSplit> splits_by_repeat;
  for (int r = 0; r < protocol.repeats; ++r) splits_by_repeat.push_back(split_half(takes, scale, 1000 + r));
  for (const auto& action : actions_of(takes, scale)) {
    if (!splits(takes, scale, action)) continue;
    for (int components : protocol.pca_components) {
      MotionModelTrainer t = trainer;
      t.pca_components = components;
      for (double fraction : protocol.pair_fractions) {
        std::vector<Trial> trials;
        for (int r = 0; r < protocol.repeats; ++r) {
          const auto& s = splits_by_repeat[r];
          trials.push_back(ranker_trial(takes, features, scale, t, of_action(takes, s.train, action),
                                        of_action(takes, s.test, action), fraction, 1 + r));
        }
        results.push_back(summarize(action, scale, "ranker per-action", features_label(t), fraction, trials));
      }
    }
    std::vector<Trial> pooled, baseline;
    for (int r = 0; r < protocol.repeats; ++r) {
      const auto& s = splits_by_repeat[r];
      pooled.push_back(ranker_trial(takes, features, scale, trainer, s.train, of_action(takes, s.test, action), 1.0, 1 + r));
      baseline.push_back(baseline_trial(takes, scale, of_action(takes, s.train, action), of_action(takes, s.test, action)));
    }
    results.push_back(summarize(action, scale, "ranker pooled", features_label(trainer), 1.0, pooled));
    results.push_back(summarize(action, scale, "baseline ridge", "rotation statistics", 1.0, baseline));
  }
  return results;
}

std::vector<RankingResult> leave_one_action_out(const std::vector<Take>& takes, const std::vector<Matrix>& features,
                                                const EmotionScale& scale, const MotionModelTrainer& trainer) {
  std::vector<RankingResult> results;
  std::vector<int> on_scale;
  for (int i = 0; i < static_cast<int>(takes.size()); ++i)
    if (scale.level(takes[i].style) >= 0) on_scale.push_back(i);
  const auto model_trials = action_out_trials(takes, features, scale, trainer, on_scale);
  std::vector<std::pair<std::string, Trial>> baseline_trials;
  for (const auto& [action, model] : model_trials) {
    std::vector<int> train, test;
    for (int i : on_scale) (takes[i].action == action ? test : train).push_back(i);
    baseline_trials.emplace_back(action, baseline_trial(takes, scale, train, test));
    results.push_back(summarize(action, scale, "ranker pooled", features_label(trainer), 1.0, {model}));
    results.push_back(summarize(action, scale, "baseline ridge", "rotation statistics", 1.0, {baseline_trials.back().second}));
  }
  if (!model_trials.empty()) {
    const int pairs = std::accumulate(model_trials.begin(), model_trials.end(), 0,
                                      [](int n, const auto& t) { return n + t.second.pairs; });
    std::vector<Trial> model_all, baseline_all;
    for (const auto& [action, t] : model_trials) model_all.push_back(t);
    Trial m{pooled_accuracy(model_trials), pairs, 0.0, summarize("", scale, "", "", 1.0, model_all).scaling};
    Trial b{pooled_accuracy(baseline_trials), pairs, 0.0, ""};
    results.push_back(summarize("all", scale, "ranker pooled", features_label(trainer), 1.0, {m}));
    results.push_back(summarize("all", scale, "baseline ridge", "rotation statistics", 1.0, {b}));
  }
  return results;
}

double keyframe_reconstruction_error(const std::vector<Take>& takes, int q) {
  double sum = 0.0;
  for (const auto& t : takes) {
    const Matrix& p = t.motion.positions;
    sum += mean_joint_error(p, reconstruct_from_keyframes(p, select_keyframes(p, q)));
  }
  return takes.empty() ? NAN : sum / takes.size();
}

std::vector<SynthesisError> heldout_synthesis_error(const std::vector<Take>& takes, const std::vector<Matrix>& features,
                                                    const EmotionScale& scale, const MotionModelTrainer& trainer,
                                                    std::uint64_t seed) {
  std::vector<SynthesisError> results;
  const TakeSplit split = split_half(takes, scale, seed);
  for (const auto& action : actions_of(takes, scale)) {
    if (!splits(takes, scale, action)) continue;
    const std::vector<int> train = of_action(takes, split.train, action), test = of_action(takes, split.test, action);
    // The model sees the training half only (its regressor too).
    std::vector<Take> train_takes;
    std::vector<Matrix> train_features;
    for (int i : train) train_takes.push_back(takes[i]), train_features.push_back(features[i]);
    std::vector<int> all(train.size());
    std::iota(all.begin(), all.end(), 0);
    MotionModel model;
    try {
      model = trainer.train(train_takes, train_features, scale, action, all, "per-action");
    } catch (const InvalidArgument&) {
      continue;  // the training half lacks a class
    }
    const emotune::Pca* pca = model.use_pca ? &model.pca : nullptr;
    // The class mean on the keyframes the model learned from.
    if (model.keyframe_source == KeyframeSource::Registered) train_features = trainer.registered_features(train_takes, all);
    // level -> mean motion vector (and mean registered one, for registered poses)
    const auto class_means = [&](const std::vector<Matrix>& keyframe_features, const emotune::Pca* basis) {
      std::map<int, std::pair<Vector, int>> sums;
      for (std::size_t k = 0; k < train_takes.size(); ++k) {
        const Vector v = motion_vector(keyframe_features[k], basis);
        auto& [sum, count] = sums[scale.level(train_takes[k].style)];
        sum = count == 0 ? v : Vector(sum + v);
        ++count;
      }
      std::map<int, Vector> means;
      for (const auto& [level, sum] : sums) means[level] = sum.first / sum.second;
      return means;
    };
    const std::map<int, Vector> class_mean = class_means(train_features, pca);
    const std::map<int, Vector> class_mean_poses =
        model.registered_poses
            ? class_means(trainer.registered_features(train_takes, all), model.use_pca ? &model.registered_poses->pca : nullptr)
                               : std::map<int, Vector>{};
    SynthesisError e;
    e.action = action;
    for (int i : test) {
      const Take& t = takes[i];
      const double s = model.strength(t.motion);
      const Matrix target = t.motion.positions;
      const Matrix synthesized = model.synthesize_unchecked(s).positions * model.metres_per_unit;
      const int level = scale.level(t.style);
      const auto mean_motion = [&](const DetailDonor* donor) -> Matrix {
        DecodeOptions options;
        if (model.registered_poses) options.pose_vector = &class_mean_poses.at(level);
        options.donor = donor;
        return decode(model, class_mean.at(level), options).positions * model.metres_per_unit;
      };
      e.model += dtw_mean_joint_error(synthesized, target);
      e.class_mean += dtw_mean_joint_error(mean_motion(nullptr), target);
      e.class_mean_detail += dtw_mean_joint_error(mean_motion(model.detail.nearest(s)), target);
      ++e.takes;
    }
    if (e.takes == 0) continue;
    e.model /= e.takes;
    e.class_mean /= e.takes;
    e.class_mean_detail /= e.takes;
    e.detail_gain = model.detail.empty() ? 0.0 : model.detail.gain;
    results.push_back(e);
  }
  return results;
}

ClassMotion class_motion(const std::vector<Take>& takes, const EmotionScale& scale, const std::string& action) {
  ClassMotion c;
  double speed[2] = {0, 0}, duration[2] = {0, 0};
  int count[2] = {0, 0};
  for (const auto& t : takes) {
    if (t.action != action) continue;
    const int k = t.style == scale.neutral ? 0 : t.style == scale.strongest() ? 1 : -1;
    if (k < 0) continue;
    speed[k] += mean_wrist_speed(t.motion);  // takes are normalized: metres
    duration[k] += t.motion.duration();
    ++count[k];
  }
  if (count[0] > 0) c.neutral_wrist_speed = speed[0] / count[0], c.neutral_duration = duration[0] / count[0];
  if (count[1] > 0) c.strongest_wrist_speed = speed[1] / count[1], c.strongest_duration = duration[1] / count[1];
  return c;
}


std::vector<Expressiveness> heldout_expressiveness(const std::vector<Take>& takes, const std::vector<Matrix>& features,
                                                   const EmotionScale& scale, const MotionModelTrainer& trainer,
                                                   std::uint64_t seed) {
  std::vector<Expressiveness> results;
  const TakeSplit split = split_half(takes, scale, seed);
  for (const auto& action : actions_of(takes, scale)) {
    if (!splits(takes, scale, action)) continue;
    const std::vector<int> train = of_action(takes, split.train, action), test = of_action(takes, split.test, action);
    std::vector<Take> train_takes, test_takes;
    std::vector<Matrix> train_features;
    for (int i : train) train_takes.push_back(takes[i]), train_features.push_back(features[i]);
    for (int i : test) test_takes.push_back(takes[i]);
    std::vector<int> all(train.size());
    std::iota(all.begin(), all.end(), 0);
    try {
      const MotionModel model = trainer.train(train_takes, train_features, scale, action, all, "per-action");
      results.push_back(expressiveness(model, test_takes, scale));
    } catch (const InvalidArgument&) {
      continue;  // a half lacks a class
    }
  }
  return results;
}

}  // namespace emotune::motion
