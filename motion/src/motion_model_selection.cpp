#include "motion_model_selection.h"

#include <algorithm>
#include <cmath>
#include <iterator>
#include <limits>
#include <optional>
#include <map>
#include <numeric>
#include <set>

#include "emotune/core/parallel.h"
#include "emotune/motion/dynamic_time_warping.h"
#include "emotune/motion/floor_contact.h"
#include "emotune/motion/keyframe_registration.h"
#include "emotune/motion/motion_decoder.h"
#include "emotune/motion/motion_detail.h"
#include "emotune/motion/motion_features.h"
#include "emotune/motion/motion_exemplars.h"
#include "emotune/motion/motion_metrics.h"
#include "emotune/motion/motion_response.h"

namespace emotune::motion {

namespace {
// Mean squared log error per take (speed and duration) by which the duration must beat
// the mean joint speed as the tempo's target: about 10 % in either, less is noise.
constexpr double kTimingErrorFloor = 0.01;
// The detail is kept only where its cross-validated DTW error is below (1 - this) x the
// error without it: smaller gains are noise between the two halvings.
constexpr double kDetailGainFloor = 0.01;
// The peak joint speed a calibrated donor may reach, times the fastest training joint: what
// strength_response's speed limit allows.
constexpr double kPeakSpeedFactor = 1.2;

double log_timing(const Motion& metres, TempoTarget target) { return std::log(std::max(timing(metres, target), 1e-6)); }

// +1 or -1: whether the strongest class's takes have a larger mean of `value` than the
// neutral class's.
template <typename Value>
double data_direction(const std::vector<Take>& takes, const std::vector<int>& own, const std::vector<int>& levels,
                      int neutral, int strongest, Value value) {
  double sum[2] = {0, 0};
  int count[2] = {0, 0};
  for (std::size_t k = 0; k < own.size(); ++k) {
    const int c = levels[k] == neutral ? 0 : levels[k] == strongest ? 1 : -1;
    if (c >= 0) sum[c] += value(takes[own[k]].motion), ++count[c];
  }
  return sum[1] / count[1] > sum[0] / count[0] ? 1.0 : -1.0;
}

}  // namespace

// The weight decay of `candidates` with the least squared motion-vector error over
// `folds` class-stratified folds (strengths -> vectors), trying every (candidate, fold)
// in parallel.
double cross_validated_weight_decay(const emotune::MlpRegressorTrainer& base, const std::vector<double>& candidates,
                                    int folds, const Vector& strengths, const Matrix& vectors,
                                    const std::vector<int>& levels) {
  std::vector<int> fold(levels.size());
  std::map<int, int> seen;
  for (std::size_t i = 0; i < levels.size(); ++i) fold[i] = seen[levels[i]]++ % folds;
  std::vector<double> error(candidates.size() * folds, 0.0);
  emotune::parallel_for(error.size(), 0, [&](std::size_t task) {
    const int f = static_cast<int>(task % folds);
    std::vector<Eigen::Index> in, out;
    for (std::size_t i = 0; i < fold.size(); ++i) (fold[i] == f ? out : in).push_back(static_cast<Eigen::Index>(i));
    if (in.size() < 2 || out.empty()) return;
    Vector s(static_cast<Eigen::Index>(in.size()));
    Matrix Y(s.size(), vectors.cols());
    for (std::size_t i = 0; i < in.size(); ++i) s[i] = strengths[in[i]], Y.row(i) = vectors.row(in[i]);
    emotune::MlpRegressorTrainer trainer = base;
    trainer.weight_decay = candidates[task / folds];
    const emotune::StrengthRegressor regressor = trainer.train(s, Y);
    for (Eigen::Index i : out) error[task] += (regressor.predict(strengths[i]) - vectors.row(i).transpose()).squaredNorm();
  });
  std::size_t best = 0;
  for (std::size_t c = 0; c < candidates.size(); ++c) {
    double sum = 0, best_sum = 0;
    for (int f = 0; f < folds; ++f) sum += error[c * folds + f], best_sum += error[best * folds + f];
    if (sum < best_sum) best = c;
  }
  return candidates[best];
}

namespace {
// Mean speed of the joints about the root's horizontal position (m/s; metres in): how much
// the limbs move, whatever the travel.
double mean_limb_speed(const Motion& motion, int root) {
  Motion relative = motion;
  relative.positions = root_relative_poses(motion.positions, root);
  const Matrix speeds = joint_speeds(relative);
  return speeds.size() > 0 ? speeds.mean() : 0.0;
}

}  // namespace

// Mean over `own` of the root's straight-line horizontal travel per second (m/s; metres in).
double mean_travel_speed(const std::vector<Take>& takes, const std::vector<int>& own, int root) {
  double sum = 0.0;
  for (int i : own) {
    const Motion& m = takes[i].motion;
    if (m.frame_count() < 2 || m.duration() <= 0) continue;
    const Eigen::Vector3d travel = m.position(m.frame_count() - 1, root) - m.position(0, root);
    sum += std::hypot(travel.x(), travel.z()) / m.duration();
  }
  return sum / static_cast<double>(own.size());
}

// Mean squared log ratio of the synthesis' limb speed at each own take's strength to the take's.
double limb_speed_error(const MotionModel& model, const Vector& strengths, const std::vector<Take>& takes,
                        const std::vector<int>& own) {
  double error = 0.0;
  for (std::size_t k = 0; k < own.size(); ++k) {
    Motion synthesized = model.synthesize_unchecked(strengths[static_cast<Eigen::Index>(k)]);
    synthesized.positions *= model.metres_per_unit;
    const double ratio = mean_limb_speed(synthesized, model.root_joint) /
                         std::max(mean_limb_speed(takes[own[k]].motion, model.root_joint), 1e-9);
    error += std::pow(std::log(std::max(ratio, 1e-9)), 2);
  }
  return error / static_cast<double>(own.size());
}

// The tempo is measured on each take's own motion vector as the decoder plays it (13
// keyframes smooth a walk's swing away, so the takes themselves move faster than any
// decoded motion can). Its target is first the one with which synthesis across the
// strengths a user can ask for changes both the wrist speed and the duration
// monotonically the way the takes do (strength_response: |Spearman rho| >= 0.9; the
// takes' class means give the direction); among equals, the one
// whose synthesis at the takes' strengths reproduces their speed and duration best
// (squared log errors; the earlier of kTempoTargets unless a later one does better by
// kTimingErrorFloor per take): a regressor through two takes reproduces them all alike,
// to noise, and a class mean of 20 takes does not. `model` is complete but for its tempo;
// `levels` are the class levels of the `own` takes.
// Returns how many of the two (wrist speed, duration) the chosen tempo makes monotone.
int fit_tempo(MotionModel& model, const Vector& strengths, const Matrix& own_vectors, const std::vector<Take>& takes,
              const std::vector<int>& own, const std::vector<int>& levels, int neutral, int strongest) {
  const Eigen::Index n = own_vectors.rows();
  constexpr int kTargets = static_cast<int>(std::size(kTempoTargets));
  Matrix decoded_timing[kTargets];
  for (auto& t : decoded_timing) t.resize(n, 1);
  for (Eigen::Index k = 0; k < n; ++k) {
    DecodeOptions untimed;
    untimed.plant_feet = false;
    Motion decoded = decode(model, own_vectors.row(k).transpose(), untimed);
    decoded.positions *= model.metres_per_unit;
    for (TempoTarget target : kTempoTargets) decoded_timing[static_cast<int>(target)](k, 0) = log_timing(decoded, target);
  }
  const double wrist_direction = data_direction(takes, own, levels, neutral, strongest, mean_wrist_speed);
  const double duration_direction =
      data_direction(takes, own, levels, neutral, strongest, [](const Motion& m) { return m.duration(); });
  model.tempo.beyond_training =
      wrist_direction == duration_direction ? Tempo::Beyond::MotionHeld : Tempo::Beyond::TimingGoesOn;
  int best = -1, best_monotone = -1;
  double best_error = 0.0;
  for (TempoTarget target : kTempoTargets) {
    model.tempo.target = target;
    model.tempo.line = emotune::LinearRegressorTrainer{}.train(strengths, decoded_timing[static_cast<int>(target)]);
    double error = 0.0;
    for (Eigen::Index k = 0; k < n; ++k) {
      Motion synthesized = model.synthesize_unchecked(strengths[k]);
      synthesized.positions *= model.metres_per_unit;
      for (TempoTarget measured : {TempoTarget::MeanJointSpeed, TempoTarget::Duration})
        error += std::pow(log_timing(synthesized, measured) - log_timing(takes[own[k]].motion, measured), 2);
    }
    error /= static_cast<double>(n);
    const StrengthResponse response = strength_response(model);
    const int monotone = (wrist_direction * response.rho_wrist_speed >= 0.9) +
                         (duration_direction * response.rho_duration >= 0.9);
    if (monotone > best_monotone || (monotone == best_monotone && error < best_error - kTimingErrorFloor))
      best = static_cast<int>(target), best_monotone = monotone, best_error = error;
  }
  model.tempo.target = kTempoTargets[best];
  model.tempo.line = emotune::LinearRegressorTrainer{}.train(strengths, decoded_timing[best]);
  return best_monotone;
}

// MotionModelTrainer::detail_gains' choice for the `own` takes of one action (see there):
// 0 when no gain wins by kDetailGainFloor or no halving holds every class in both halves.
// The half models learn from the keyframes `model` chose (choosing again costs twice the time).
double cross_validated_detail_gain(const MotionModelTrainer& trainer, const MotionModel& model,
                                   const std::vector<Take>& takes, const std::vector<Matrix>& features,
                                   const EmotionScale& scale, const std::vector<int>& own,
                                   std::optional<Expressiveness>* heldout) {
  std::vector<Take> action_takes;
  for (int i : own) action_takes.push_back(takes[i]);
  MotionModelTrainer inner = trainer;
  inner.detail_gains = {1.0};
  inner.synthesis = MotionModelTrainer::Synthesis::Keyframes;  // the detail is the keyframes'
  std::optional<Expressiveness> exemplar_heldout;
  using Choice = MotionModelTrainer::KeyframeChoice;
  inner.keyframe_choice =
      model.registered_poses                               ? Choice::RegisteredPoses
      : model.keyframe_source == KeyframeSource::Registered ? Choice::Registered
                                                            : Choice::PerTake;
  std::vector<double> gains = {0.0};
  gains.insert(gains.end(), trainer.detail_gains.begin(), trainer.detail_gains.end());
  std::vector<double> error(gains.size(), 0.0);
  std::vector<Expressiveness> first_split(gains.size());
  for (std::uint64_t seed : trainer.detail_cv_seeds) {
    const TakeSplit split = split_half(action_takes, scale, seed);
    std::set<int> train_levels, test_levels;
    for (int i : split.train) train_levels.insert(scale.level(action_takes[i].style));
    for (int i : split.test) test_levels.insert(scale.level(action_takes[i].style));
    if (test_levels.size() < scale.levels.size() || train_levels.size() < scale.levels.size()) return 0.0;
    std::vector<Take> half;
    std::vector<Matrix> half_features;
    for (int i : split.train) half.push_back(action_takes[i]), half_features.push_back(features[own[i]]);
    std::vector<int> all(half.size());
    std::iota(all.begin(), all.end(), 0);
    const MotionModel half_model = inner.train(half, half_features, scale, model.action, all, "per-action");
    std::vector<double> take_error(split.test.size() * gains.size(), 0.0);
    emotune::parallel_for(take_error.size(), 0, [&](std::size_t task) {
      const Take& t = action_takes[split.test[task / gains.size()]];
      MotionModel m = half_model;
      m.detail.gain = gains[task % gains.size()];
      take_error[task] =
          dtw_mean_joint_error(m.synthesize_unchecked(m.strength(t.motion)).positions * m.metres_per_unit, t.motion.positions);
    });
    for (std::size_t task = 0; task < take_error.size(); ++task) error[task % gains.size()] += take_error[task];
    if (heldout && seed == trainer.detail_cv_seeds.front()) {
      std::vector<Take> test;
      for (int i : split.test) test.push_back(action_takes[i]);
      // The half model's donors are calibrated at gain 1, which any kept gain then gets
      // back in the written model (its donors calibrated at that gain): with or without.
      emotune::parallel_for(gains.size(), 0, [&](std::size_t g) {
        MotionModel m = half_model;
        m.detail.gain = gains[g] > 0 ? 1.0 : 0.0;
        first_split[g] = expressiveness(m, test, scale);
      });
      if (trainer.synthesis == MotionModelTrainer::Synthesis::Exemplars) {
        MotionModel m = half_model;
        std::vector<int> half_levels;
        Vector half_strengths(static_cast<Eigen::Index>(half.size()));
        for (std::size_t i = 0; i < half.size(); ++i)
          half_levels.push_back(scale.level(half[i].style)), half_strengths[i] = m.strength(half[i].motion);
        m.exemplars = fit_exemplars(m, half, all, half_strengths, half_levels);
        exemplar_heldout = expressiveness(m, test, scale);
      }
    }
  }
  std::size_t best = 0;
  for (std::size_t g = 1; g < gains.size(); ++g)
    if (error[g] < error[best]) best = g;
  if (!(error[best] < (1.0 - kDetailGainFloor) * error[0])) best = 0;
  if (heldout) *heldout = exemplar_heldout ? *exemplar_heldout : first_split[best];
  return gains[best];
}

MotionExemplars fit_exemplars(const MotionModel& model, const std::vector<Take>& takes,
                              const std::vector<int>& selected, const Vector& strengths,
                              const std::vector<int>& levels) {
  std::map<int, int> per_level;
  for (int level : levels) ++per_level[level];
  for (const auto& [level, count] : per_level)
    if (count < kMinTakesPerExemplarClass) return {};
  // A take's drift replaced by its class's and its bones restored can move a standing
  // foot by a fifth more: the exemplar is chosen as synthesis will play it.
  const auto as_played = [&model](Matrix& positions) {
    restore_bone_lengths(positions, model.skeleton, model.bone_lengths, model.rigid);
    if (model.floor) keep_feet_above_floor(positions, find_legs(model.skeleton), model.floor->height);
  };
  MotionExemplars exemplars = motion_exemplars(takes, selected, strengths, levels, model.root_joint, as_played);
  for (Exemplar& e : exemplars.takes) {
    restore_bone_lengths(e.positions, model.skeleton, model.bone_lengths, model.rigid);
    e.positions = (e.positions * 1e6).array().round() / 1e6;
  }
  return exemplars;
}

void calibrate_donor_gains(MotionModel& model, const std::vector<double>& hand_speeds) {
  if (model.detail.empty() || wrist_joints(model.skeleton).empty()) return;
  // A grid, not a bisection: the speed limiter cuts a segment's whole detail where a larger
  // gain outruns it, so the hand speed is not monotone in the gain.
  constexpr double kGains[] = {0.5, 0.75, 1.0, 1.25, 1.5, 2.0, 2.5, 3.0};
  emotune::parallel_for(model.detail.donors.size(), 0, [&](std::size_t d) {
    MotionModel m = model;  // a copy per donor: the others keep their gains meanwhile
    DetailDonor& donor = m.detail.donors[d];
    double best = 1.0, best_error = std::numeric_limits<double>::infinity();
    // The strengths a user can ask for at which this donor plays.
    std::vector<double> plays_at;
    for (double s = kMinStrength; s <= kMaxStrength + 1e-9; s += 0.25)
      if (m.detail.nearest(s) == &donor) plays_at.push_back(s);
    const auto too_fast = [&](double s) {
      Motion synthesized = m.synthesize_unchecked(s);
      synthesized.positions *= synthesized.metres_per_unit;
      const Matrix speeds = joint_speeds(synthesized);
      return speeds.size() > 0 && speeds.maxCoeff() > kPeakSpeedFactor * model.max_joint_speed;
    };
    for (double gain : kGains) {
      donor.gain = gain;
      const double hands = motion_metrics(m.synthesize_unchecked(donor.strength)).group_speed(JointGroup::Hands);
      const double error = std::abs(std::log(std::max(hands, 1e-9) / hand_speeds[d]));
      if (!(error < best_error)) continue;
      // A gain whose detail the speed limiter cannot hold (the floor and the planted feet
      // come after it) is no candidate; 1, as before calibration, always is.
      if (gain != 1.0 && std::any_of(plays_at.begin(), plays_at.end(), too_fast)) continue;
      best = gain, best_error = error;
    }
    model.detail.donors[d].gain = best;
  });
}

}  // namespace emotune::motion
