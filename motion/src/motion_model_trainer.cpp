#include "emotune/motion/motion_model_trainer.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>
#include <map>
#include <numeric>
#include <stdexcept>

#include "emotune/core/metrics.h"
#include "emotune/core/pairs.h"
#include "emotune/core/parallel.h"
#include "emotune/motion/floor_contact.h"
#include "emotune/motion/keyframe_registration.h"
#include "emotune/motion/keyframes.h"
#include "emotune/motion/motion_decoder.h"
#include "emotune/motion/motion_features.h"
#include "emotune/motion/motion_exemplars.h"
#include "emotune/motion/motion_metrics.h"
#include "motion_model_selection.h"

namespace emotune::motion {

const char* ranker_scaling_name(RankerScaling scaling) {
  switch (scaling) {
    case RankerScaling::Global: return "global";
    case RankerScaling::PerActionZScore: return "per-action z-score";
    case RankerScaling::Chosen: return "chosen";
  }
  return "";
}

namespace {
void require_keyframes(const Take& t, int keyframes) {
  if (t.motion.frame_count() < keyframes)
    throw InvalidArgument(t.path + ": " + std::to_string(t.motion.frame_count()) + " frames, fewer than " +
                                std::to_string(keyframes) + " keyframes");
}
}  // namespace

std::vector<Matrix> MotionModelTrainer::features(const std::vector<Take>& takes) const {
  for (const Take& t : takes) require_keyframes(t, keyframes);
  std::vector<Matrix> out(takes.size());
  emotune::parallel_for(takes.size(), 0, [&](std::size_t i) {
    const Motion& m = takes[i].motion;
    out[i] = keyframe_features(m.positions, select_keyframes(m.positions, keyframes), m.frame_rate, moving_root(m));
  });
  return out;
}

std::vector<std::vector<int>> MotionModelTrainer::registered_keyframe_indices(const std::vector<Take>& takes,
                                                                              const std::vector<int>& selected) const {
  for (int i : selected) require_keyframes(takes.at(i), keyframes);
  const std::size_t n = selected.size();
  std::vector<Matrix> poses(n), coarse(n);
  emotune::parallel_for(n, 0, [&](std::size_t k) {
    const Motion& m = takes[selected[k]].motion;
    poses[k] = root_relative_poses(m.positions, moving_root(m));
    coarse[k] = poses[k](Eigen::seq(0, Eigen::last, 3), Eigen::all);  // the pairwise DTW is most of the time
  });
  const std::size_t reference = medoid_by_dtw(coarse);
  std::vector<std::vector<int>> matched(n);
  std::vector<const Matrix*> positions(n);
  emotune::parallel_for(n, 0, [&](std::size_t k) {
    matched[k] = matched_frames(poses[reference], poses[k]);
    positions[k] = &takes[selected[k]].motion.positions;
  });
  const std::vector<int> reference_keys = select_common_keyframes(positions, matched, keyframes);
  std::vector<std::vector<int>> out(n);
  for (std::size_t k = 0; k < n; ++k)
    out[k] = registered_keyframes(matched[k], reference_keys, takes[selected[k]].motion.frame_count());
  return out;
}

std::vector<Matrix> MotionModelTrainer::registered_features(const std::vector<Take>& takes,
                                                            const std::vector<int>& selected) const {
  const std::vector<std::vector<int>> keys = registered_keyframe_indices(takes, selected);
  std::vector<Matrix> out(selected.size());
  for (std::size_t k = 0; k < selected.size(); ++k) {
    const Motion& m = takes[selected[k]].motion;
    out[k] = keyframe_features(m.positions, keys[k], m.frame_rate, moving_root(m));
  }
  return out;
}

emotune::Pca MotionModelTrainer::fit_pca(const std::vector<Matrix>& features, const std::vector<int>& selected) const {
  if (pca_components <= 0) return {};
  Matrix rows(static_cast<Eigen::Index>(selected.size()) * keyframes, features.at(selected.at(0)).cols());
  for (std::size_t i = 0; i < selected.size(); ++i) rows.middleRows(i * keyframes, keyframes) = features[selected[i]];
  emotune::PcaTrainer trainer;
  trainer.components = pca_components;
  return trainer.train(rows);
}

Matrix MotionModelTrainer::motion_vectors(const std::vector<Matrix>& features, const std::vector<int>& selected,
                                          const emotune::Pca* pca) const {
  Matrix X;
  for (std::size_t i = 0; i < selected.size(); ++i) {
    const Vector v = motion_vector(features[selected[i]], pca);
    if (i == 0) X.resize(static_cast<Eigen::Index>(selected.size()), v.size());
    X.row(static_cast<Eigen::Index>(i)) = v.transpose();
  }
  return X;
}

Matrix MotionModelTrainer::ranking_vectors(const std::vector<Take>& takes, const std::vector<Matrix>& features,
                                           const std::vector<int>& selected, const emotune::Pca* pca) const {
  const Matrix vectors = motion_vectors(features, selected, pca);
  if (ranker_input == RankerInput::MotionVector) return vectors;
  Matrix out;
  for (std::size_t i = 0; i < selected.size(); ++i) {
    const Motion& m = takes[selected[i]].motion;
    const Vector row = ranker_input_row(ranker_input, vectors.row(i).transpose(), m, moving_root(m));
    if (i == 0) out.resize(vectors.rows(), row.size());
    out.row(i) = row.transpose();
  }
  return out;
}

Matrix MotionModelTrainer::scaled_ranking_vectors(const std::vector<Take>& takes, const std::vector<Matrix>& features,
                                                  const std::vector<int>& selected, const emotune::Pca* pca,
                                                  ActionScales* scales) const {
  if (ranker_scaling == RankerScaling::Chosen)
    throw std::logic_error("scaled_ranking_vectors: resolve RankerScaling::Chosen first");
  const Matrix rows = ranking_vectors(takes, features, selected, pca);
  if (ranker_scaling == RankerScaling::Global) return rows;
  std::vector<std::string> actions;
  for (int i : selected) actions.push_back(takes[i].action);
  scales->fit(rows, actions);
  return scales->apply(rows, actions);
}

emotune::LinearRanker MotionModelTrainer::train_ranker(const Matrix& vectors, const std::vector<int>& levels,
                                                       double pair_fraction, std::uint64_t seed) const {
  emotune::PairSampling sampling;
  sampling.fraction = pair_fraction;
  sampling.seed = seed;
  const emotune::PairSet pairs = emotune::pairs_from_classes(levels, sampling);
  if (pairs.ordered.empty()) return {};
  emotune::RankSvmTrainer trainer;
  trainer.C = ranker_C;
  // Standardized columns, so the margin weighs every component alike; the scaling is
  // folded back into the weights.
  const auto [mean, scale] = column_mean_and_scale(vectors);
  const Matrix Z = (vectors.rowwise() - mean.transpose()).array().rowwise() / scale.transpose().array();
  emotune::LinearRanker ranker = trainer.train(Z, pairs);
  ranker.weights = ranker.weights.cwiseQuotient(scale);
  const Vector scores = ranker.score(vectors);
  ranker.score_mean = scores.mean();
  return ranker;
}


namespace {

double seconds_since(std::chrono::steady_clock::time_point start) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
}

// The takes of the action being trained, with what the steps below learn about them.
struct ActionTakes {
  std::vector<int> all_levels;  // per take of the set: its level on the scale (-1 off it)
  std::vector<int> own;         // the action's takes on the scale
  std::vector<int> own_levels;  // their levels
  std::vector<int> in_order;    // 0 .. own.size() - 1: the own takes among themselves
  std::vector<Matrix> own_features;
  int neutral = 0, strongest = 0, neutral_count = 0, strongest_count = 0;
  Vector strengths;             // the ranker's strength of each own take
};

// Step 1: the action's takes on the scale; throws InvalidArgument when a class it needs
// is missing.
ActionTakes action_takes(const std::vector<Take>& takes, const std::vector<Matrix>& features,
                         const EmotionScale& scale, const std::string& action) {
  ActionTakes a;
  for (const auto& t : takes) a.all_levels.push_back(scale.level(t.style));
  for (int i = 0; i < static_cast<int>(takes.size()); ++i)
    if (takes[i].action == action && a.all_levels[i] >= 0) a.own.push_back(i);
  a.neutral = scale.level(scale.neutral);
  a.strongest = static_cast<int>(scale.levels.size()) - 1;
  for (int i : a.own) {
    a.neutral_count += a.all_levels[i] == a.neutral;
    a.strongest_count += a.all_levels[i] == a.strongest;
    a.own_levels.push_back(a.all_levels[i]);
    a.own_features.push_back(features[i]);
  }
  if (a.neutral_count == 0 || a.strongest_count == 0)
    throw InvalidArgument("action '" + action + "' has no '" + scale.neutral + "' or no '" + scale.strongest() +
                          "' take: cannot train the " + scale.name + " model");
  a.in_order.resize(a.own.size());
  std::iota(a.in_order.begin(), a.in_order.end(), 0);
  return a;
}

// Step 2: PCA, ranker and the strength units (neutral and strongest class means) on
// `ranker_takes`; sets a.strengths.
void fit_ranker(const MotionModelTrainer& trainer, const std::vector<Take>& takes, const std::vector<Matrix>& features,
                const EmotionScale& scale, const std::vector<int>& ranker_takes, MotionModel& model, ActionTakes& a) {
  std::vector<int> ranked, ranked_levels;
  for (int i : ranker_takes)
    if (a.all_levels[i] >= 0) ranked.push_back(i), ranked_levels.push_back(a.all_levels[i]);
  // The PCA shapes the regressor's output: fitted on the action's own takes, unless a pooled
  // ranker scores motion vectors, which then need one basis for every action (a basis
  // fitted on all actions spends its components on how they differ: held-out synthesis
  // of run 28.7 cm against 21.1 with its own).
  model.pca = trainer.fit_pca(features, trainer.ranker_input == RankerInput::Statistics ? a.own : ranked);
  const emotune::Pca* pca = model.use_pca ? &model.pca : nullptr;
  MotionModelTrainer resolved = trainer;
  if (model.ranker_scope != "pooled") resolved.ranker_scaling = RankerScaling::Global;
  if (resolved.ranker_scaling == RankerScaling::Chosen)
    resolved.ranker_scaling = choose_ranker_scaling(takes, features, scale, trainer, ranked);
  ActionScales scales;
  model.ranker =
      trainer.train_ranker(resolved.scaled_ranking_vectors(takes, features, ranked, pca, &scales), ranked_levels);
  if (model.ranker.weights.size() == 0)
    throw InvalidArgument("action '" + model.action + "': no ordered pair to train the " + scale.name + " ranker");
  // Scores on this action's own scale; its mean shift is a constant, which the strength
  // units (neutral and strongest class means) cancel.
  if (resolved.ranker_scaling == RankerScaling::PerActionZScore)
    model.ranker.weights = model.ranker.weights.cwiseQuotient(scales.scale.at(model.action));
  const Vector own_scores = model.ranker.score(trainer.ranking_vectors(takes, features, a.own, pca));
  double neutral_sum = 0, strongest_sum = 0;
  for (std::size_t k = 0; k < a.own.size(); ++k) {
    if (a.own_levels[k] == a.neutral) neutral_sum += own_scores[k];
    if (a.own_levels[k] == a.strongest) strongest_sum += own_scores[k];
  }
  if (resolved.ranker_scaling == RankerScaling::PerActionZScore) {  // the score statistics on the folded weights
    model.ranker.score_mean = own_scores.mean();
    model.ranker.score_std = std::max(std::sqrt((own_scores.array() - own_scores.mean()).square().mean()), 1e-12);
  }
  model.neutral_score = neutral_sum / a.neutral_count;
  model.strongest_score = strongest_sum / a.strongest_count;
  if (!(model.strongest_score > model.neutral_score))
    throw InvalidArgument("action '" + model.action + "': the " + scale.name + " ranker scores '" + scale.strongest() +
                          "' takes no higher than '" + scale.neutral + "' ones");
  a.strengths = (own_scores.array() - model.neutral_score) / (model.strongest_score - model.neutral_score);
  model.min_training_strength = a.strengths.minCoeff();
  model.max_training_strength = a.strengths.maxCoeff();
}

// Step 3: what synthesis keeps of the takes' bodies: skeleton, unit, rate, bone lengths,
// rigid bones, moving root, the fastest joint, the floor, the classes' hand speeds.
void fit_body(const std::vector<Take>& takes, const ActionTakes& a, MotionModel& model) {
  const Take& first = takes[a.own.front()];
  model.frame_rate = first.motion.frame_rate;
  model.metres_per_unit = first.source_metres_per_unit;
  model.skeleton = first.motion.skeleton;  // offsets in metres here; back to source units below
  for (auto& joint : model.skeleton.joints) {
    joint.offset /= model.metres_per_unit;
    for (auto& e : joint.end_sites) e /= model.metres_per_unit;
  }
  model.rigid = rigid_bones(first.motion);
  model.root_joint = moving_root(first.motion);
  model.bone_lengths = Vector::Zero(first.motion.joint_count());
  const std::vector<Leg> legs = find_legs(first.motion.skeleton);
  double floor_height = std::numeric_limits<double>::infinity();
  for (int i : a.own) {
    floor_height = std::min(floor_height, lowest_foot_height(takes[i].motion.positions, legs));
    model.bone_lengths += median_bone_lengths(takes[i].motion) / static_cast<double>(a.own.size());
    const Matrix speeds = joint_speeds(takes[i].motion);
    if (speeds.size() > 0) model.max_joint_speed = std::max(model.max_joint_speed, speeds.maxCoeff());
  }
  model.floor.reset();
  if (!legs.empty()) model.floor = Floor{floor_height};
  std::vector<MotionMetrics> neutral, strongest;
  for (std::size_t k = 0; k < a.own.size(); ++k) {
    if (a.own_levels[k] == a.neutral) neutral.push_back(motion_metrics(takes[a.own[k]].motion));
    if (a.own_levels[k] == a.strongest) strongest.push_back(motion_metrics(takes[a.own[k]].motion));
  }
  const auto or_zero = [](double v) { return std::isnan(v) ? 0.0 : v; };  // no hands
  model.neutral_hand_speed = or_zero(mean_metrics(neutral).group_speed(JointGroup::Hands));
  model.strongest_hand_speed = or_zero(mean_metrics(strongest).group_speed(JointGroup::Hands));
}

// The regressor strength -> motion vector on the own takes' vectors, its weight decay
// cross-validated when it is an MLP.
emotune::StrengthRegressor fit_regressor(const MotionModelTrainer& trainer, const ActionTakes& a,
                                         const Matrix& own_vectors) {
  emotune::MlpRegressorTrainer mlp = trainer.regressor;
  if (!trainer.weight_decays.empty() && static_cast<int>(a.own.size()) >= trainer.min_samples_for_mlp)
    mlp.weight_decay = cross_validated_weight_decay(trainer.regressor, trainer.weight_decays, trainer.regressor_folds,
                                                    a.strengths, own_vectors, a.own_levels);
  return emotune::train_strength_regressor(a.strengths, own_vectors, mlp, trainer.min_samples_for_mlp);
}

// The regressor and the tempo on the given keyframe features of the own takes (a PCA
// refitted on them when asked); returns fit_tempo's monotone count.
int fit_synthesis(const MotionModelTrainer& trainer, const std::vector<Take>& takes, const ActionTakes& a,
                  const std::vector<Matrix>& own_features, bool refit_pca, MotionModel& m) {
  if (refit_pca) m.pca = trainer.fit_pca(own_features, a.in_order);
  const Matrix own_vectors = trainer.motion_vectors(own_features, a.in_order, m.use_pca ? &m.pca : nullptr);
  m.regressor = fit_regressor(trainer, a, own_vectors);
  return fit_tempo(m, a.strengths, own_vectors, takes, a.own, a.own_levels, a.neutral, a.strongest);
}

// Per-take travel and timing, registered root-relative poses; returns fit_tempo's count.
// The tempo is fitted with the poses in place: they set the wrist speed it is chosen by.
int fit_registered_poses(const MotionModelTrainer& trainer, const std::vector<Take>& takes, const ActionTakes& a,
                         const std::vector<Matrix>& registered_own, MotionModel& m) {
  RegisteredPoses poses;
  if (m.use_pca) poses.pca = trainer.fit_pca(registered_own, a.in_order);
  poses.regressor =
      fit_regressor(trainer, a, trainer.motion_vectors(registered_own, a.in_order, m.use_pca ? &poses.pca : nullptr));
  m.registered_poses = std::move(poses);
  return fit_synthesis(trainer, takes, a, a.own_features, false, m);
}

// Step 4 (model selection): the keyframes the regressor and the tempo learn from, as
// trainer.keyframe_choice says (see there).
void fit_poses(const MotionModelTrainer& trainer, const std::vector<Take>& takes, const ActionTakes& a,
               MotionModel& model) {
  using Choice = MotionModelTrainer::KeyframeChoice;
  // Registered keyframes only where the ranker does not score motion vectors (its
  // keyframes stay per take).
  const bool can_register = trainer.ranker_input == RankerInput::Statistics && trainer.keyframe_choice != Choice::PerTake;
  const std::vector<Matrix> registered_own =
      can_register ? trainer.registered_features(takes, a.own) : std::vector<Matrix>{};
  if (trainer.keyframe_choice == Choice::RegisteredPoses && can_register) {
    fit_registered_poses(trainer, takes, a, registered_own, model);
    return;
  }
  const int per_take = fit_synthesis(trainer, takes, a, a.own_features, false, model);
  if (!can_register) return;
  // Registered keyframes are kept when their synthesis follows the data better. On
  // ties the per-take keyframes stay: registered ones cost held-out synthesis error
  // (energy run 24.2 cm against 21.0 on split 1, docs/design/registered-poses.md).
  int chosen = per_take;
  const MotionModel per_take_model = model;
  MotionModel registered = model;
  registered.keyframe_source = KeyframeSource::Registered;
  const int monotone = fit_synthesis(trainer, takes, a, registered_own, true, registered);
  if (trainer.keyframe_choice == Choice::Registered || monotone > per_take)
    model = std::move(registered), chosen = monotone;
  // Registered poses on the per-take travel for actions that travel, where the limbs
  // of the synthesis move as much as the takes' limbs do, strength staying as
  // monotone: a blend of per-take keyframes averages out-of-phase steps away, and the
  // figure glides (energy walk toe peak 1.5-1.9 m/s against 4.1-5.0 in the takes). In
  // place (wave, bow) there is no glide to mend, and registered poses cost held-out
  // error (energy wave 4.19 against 4.05 cm, split 1).
  if (trainer.keyframe_choice == Choice::Chosen &&
      mean_travel_speed(takes, a.own, model.root_joint) >= kMinTravelSpeedForRegisteredPoses) {
    MotionModel poses = per_take_model;
    const int monotone_poses = fit_registered_poses(trainer, takes, a, registered_own, poses);
    if (monotone_poses >= chosen && limb_speed_error(poses, a.strengths, takes, a.own) <
                                        limb_speed_error(model, a.strengths, takes, a.own) - kLimbSpeedErrorFloor)
      model = std::move(poses);
  }
}

// The detail donors of `model` (complete but for them): per class level of the `own`
// takes, `per_class` takes evenly spread over the class's strengths, each one's residual
// against the decoder's frames through its keyframes (`keys` per own take; per-take
// keyframes when empty).
MotionDetail detail_of(const MotionModel& model, const std::vector<Take>& takes, const std::vector<int>& own,
                       const Vector& strengths, const std::vector<int>& levels, const std::vector<std::vector<int>>& keys,
                       int per_class, std::vector<double>* hand_speeds) {
  std::map<int, std::vector<std::size_t>> by_class;
  for (std::size_t k = 0; k < own.size(); ++k) by_class[levels[k]].push_back(k);
  std::vector<std::size_t> chosen;
  for (auto& [level, members] : by_class) {
    std::stable_sort(members.begin(), members.end(),
                     [&](std::size_t a, std::size_t b) { return strengths[a] < strengths[b]; });
    const std::size_t n = members.size(), d = std::min<std::size_t>(n, static_cast<std::size_t>(per_class));
    for (std::size_t i = 0; i < d; ++i) chosen.push_back(members[(2 * i + 1) * n / (2 * d)]);
  }
  MotionDetail detail;
  for (std::size_t k : chosen) {
    const Motion& m = takes[own[k]].motion;
    const std::vector<int> frames = keys.empty() ? select_keyframes(m.positions, model.keyframes) : keys[k];
    DecodedKeyframes through;
    through.poses.resize(static_cast<Eigen::Index>(frames.size()), m.positions.cols());
    through.times.resize(static_cast<Eigen::Index>(frames.size()));
    for (std::size_t f = 0; f < frames.size(); ++f)
      through.poses.row(f) = m.positions.row(frames[f]), through.times[f] = frames[f] / m.frame_rate;
    const Matrix reconstruction =
        frames_on_skeleton(m.skeleton, model.bone_lengths, model.rigid, model.root_joint, through, m.frame_rate);
    detail.donors.push_back(detail_donor(m.positions, reconstruction, frames, m.skeleton, m.frame_rate,
                                         model.root_joint, strengths[static_cast<Eigen::Index>(k)]));
  }
  std::vector<std::size_t> order(detail.donors.size());
  std::iota(order.begin(), order.end(), 0);
  std::stable_sort(order.begin(), order.end(),
                   [&](std::size_t a, std::size_t b) { return detail.donors[a].strength < detail.donors[b].strength; });
  std::map<int, double> class_hand_speed;
  for (const auto& [level, members] : by_class) {
    for (std::size_t k : members)
      class_hand_speed[level] += motion_metrics(takes[own[k]].motion).group_speed(JointGroup::Hands);
    class_hand_speed[level] /= static_cast<double>(members.size());
  }
  MotionDetail sorted;
  hand_speeds->clear();
  for (std::size_t i : order) {
    sorted.donors.push_back(std::move(detail.donors[i]));
    hand_speeds->push_back(class_hand_speed[levels[chosen[i]]]);
  }
  return sorted;
}

// Step 5: the detail layer, its gain cross-validated (trainer.detail_gains), each
// donor's own gain calibrated to its take's hand speed.
void fit_detail(const MotionModelTrainer& trainer, const std::vector<Take>& takes, const std::vector<Matrix>& features,
                const EmotionScale& scale, const ActionTakes& a, MotionModel& model,
                std::optional<Expressiveness>* heldout) {
  if (trainer.detail_donors_per_class <= 0) return;
  // Residuals on the keyframes the poses were learned from (registered ones are computed
  // again here: cheaper than threading them out of the choice above).
  const bool registered = model.keyframe_source == KeyframeSource::Registered || model.registered_poses;
  const std::vector<std::vector<int>> keys =
      registered ? trainer.registered_keyframe_indices(takes, a.own) : std::vector<std::vector<int>>{};
  std::vector<double> hand_speeds;
  model.detail =
      detail_of(model, takes, a.own, a.strengths, a.own_levels, keys, trainer.detail_donors_per_class, &hand_speeds);
  model.detail.gain = trainer.detail_gains.size() == 1
                          ? trainer.detail_gains.front()
                          : cross_validated_detail_gain(trainer, model, takes, features, scale, a.own, heldout);
  if (model.detail.gain == 0.0) {
    model.detail = {};
    return;
  }
  // With calibration the cross-validation says only whether detail helps held out; each
  // donor's own gain then sets how much of it plays (the hand speed its residual loses on
  // another spline), from the detail at 1.
  if (trainer.calibrate_donor_gains) {
    model.detail.gain = 1.0;
    calibrate_donor_gains(model, hand_speeds);
  }
}

}  // namespace

MotionModel MotionModelTrainer::train(const std::vector<Take>& takes, const std::vector<Matrix>& features,
                                      const EmotionScale& scale, const std::string& action,
                                      const std::vector<int>& ranker_takes, const std::string& ranker_scope,
                                      Times* times) const {
  ActionTakes a = action_takes(takes, features, scale, action);
  MotionModel model;
  model.action = action;
  model.emotion = scale.name;
  model.ranker_scope = ranker_scope;
  model.keyframes = keyframes;
  model.use_pca = pca_components > 0;
  model.ranker_input = ranker_input;
  const auto ranker_start = std::chrono::steady_clock::now();
  fit_ranker(*this, takes, features, scale, ranker_takes, model, a);
  if (times) times->ranker = seconds_since(ranker_start);
  fit_body(takes, a, model);
  const auto regressor_start = std::chrono::steady_clock::now();
  fit_poses(*this, takes, a, model);
  fit_detail(*this, takes, features, scale, a, model, times ? &times->heldout : nullptr);
  if (synthesis == Synthesis::Exemplars)
    model.exemplars = fit_exemplars(model, takes, a.own, a.strengths, a.own_levels);
  if (times) times->regressor = seconds_since(regressor_start);
  return model;
}

}  // namespace emotune::motion
