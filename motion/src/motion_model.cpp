#include "emotune/motion/motion_model.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <iterator>
#include <limits>
#include <map>
#include <numeric>
#include <set>
#include <sstream>
#include <stdexcept>

#include "emotune/core/metrics.h"
#include "emotune/core/model_io.h"
#include "emotune/core/pairs.h"
#include "emotune/core/parallel.h"
#include "emotune/motion/dynamic_time_warping.h"
#include "emotune/motion/floor_contact.h"
#include "emotune/motion/foot_plants.h"
#include "emotune/motion/keyframe_registration.h"
#include "emotune/motion/keyframes.h"
#include "emotune/motion/motion_evaluation.h"
#include "emotune/motion/motion_features.h"

namespace emotune::motion {

namespace {

constexpr const char* kModelFormat = "emotune-motion-model";
constexpr int kModelVersion = 6;
// Passes of slowing down segments that exceed the training speed (MotionModel::decode);
// a few suffice, the cap only bounds the time.
constexpr int kMaxSpeedPasses = 20;
// Mean squared log error per take (speed and duration) by which the duration must beat
// the mean joint speed as the tempo's target: about 10 % in either, less is noise.
constexpr double kTimingErrorFloor = 0.01;
// Registered poses are chosen only when they reproduce the takes' limb speeds better by more
// than this (mean squared log ratio of synthesized to take limb speed).
constexpr double kLimbSpeedErrorFloor = 0.01;
// m/s of straight-line travel of the root: the actions that walk or run somewhere.
constexpr double kMinTravelSpeedForRegisteredPoses = 0.3;
// The detail is kept only where its cross-validated DTW error is below (1 - this) x the
// error without it: smaller gains are noise between the two halvings.
constexpr double kDetailGainFloor = 0.01;
// Metres: a bone shorter than this has no length (a helper joint at its parent).
constexpr double kZeroBoneLength = 1e-6;

// A unit direction as the rotation vector (axis x angle) that turns `reference` onto it the
// shortest way, and back (Rodrigues' formula).
Eigen::Vector3d rotation_from(const Eigen::Vector3d& reference, const Eigen::Vector3d& direction) {
  const Eigen::Vector3d axis = reference.cross(direction);
  const double sine = axis.norm(), cosine = reference.dot(direction);
  if (sine < 1e-12) return cosine > 0 ? Eigen::Vector3d::Zero() : Eigen::Vector3d(M_PI * reference.unitOrthogonal());
  return axis / sine * std::atan2(sine, cosine);
}

Eigen::Vector3d rotated(const Eigen::Vector3d& reference, const Eigen::Vector3d& rotation) {
  const double angle = rotation.norm();
  if (angle < 1e-12) return reference;
  const Eigen::Vector3d axis = rotation / angle;
  const double cosine = std::cos(angle), sine = std::sin(angle);
  return reference * cosine + axis.cross(reference) * sine + axis * axis.dot(reference) * (1 - cosine);
}

// A motion's mean joint or wrist speed (m/s, positions in metres) or duration (s).
double timing(const Motion& metres, TempoTarget target) {
  if (target == TempoTarget::Duration) return metres.duration();
  if (target == TempoTarget::MeanWristSpeed) return mean_wrist_speed(metres);
  const Matrix speeds = joint_speeds(metres);
  return speeds.size() > 0 ? speeds.mean() : 0.0;
}

double log_timing(const Motion& metres, TempoTarget target) { return std::log(std::max(timing(metres, target), 1e-6)); }

constexpr TempoTarget kTempoTargets[] = {TempoTarget::MeanJointSpeed, TempoTarget::Duration, TempoTarget::MeanWristSpeed};

// Keyframe poses -> frames. Rigid bones are splined as rotations and rebuilt with their
// training lengths down the hierarchy: splining positions would shrink a limb that turns
// between keyframes (a raised arm passes through the shoulder), and so would splining its
// direction's x, y, z, which whips the limb round where that short vector is renormalized
// (a running arm swinging 120 degrees in 4 frames: hands at 1.6 x the training speed).
// Each bone's direction is the rotation vector from its mean direction over the keyframes,
// so the spline turns it about an axis at a steady rate. Other joints are splined as
// positions; joints above the moving root (a BVH reference root) stay at their
// first-frame position; a joint on a bone of no length (a helper joint at its parent,
// CMU's LHipJoint) stays on its parent.
Matrix frames_on_skeleton(const Skeleton& skeleton, const Vector& lengths, const std::vector<bool>& rigid, int root,
                          const DecodedKeyframes& keys, double frame_rate) {
  const int J = skeleton.joint_count();
  const Eigen::Index q = keys.poses.rows();
  DecodedKeyframes rotations = keys;
  std::vector<Eigen::Vector3d> reference(J, Eigen::Vector3d::UnitY());
  std::vector<Eigen::Vector3d> directions(q);
  for (int j = 0; j < J; ++j) {
    if (!rigid[j]) continue;
    Eigen::Vector3d sum = Eigen::Vector3d::Zero();
    for (Eigen::Index k = 0; k < q; ++k) {
      directions[k] = (keys.poses.block<1, 3>(k, 3 * j) - keys.poses.block<1, 3>(k, 3 * skeleton.joints[j].parent))
                          .transpose()
                          .normalized();
      sum += directions[k];
    }
    reference[j] = sum.norm() > 1e-6 ? sum.normalized() : directions[0];
    for (Eigen::Index k = 0; k < q; ++k)
      rotations.poses.block<1, 3>(k, 3 * j) = rotation_from(reference[j], directions[k]).transpose();
  }
  // In place: a joint's splined rotation is read just before its position replaces it,
  // and its parent (earlier in the skeleton) is already a position.
  Matrix positions = frames_from_keyframes(rotations, frame_rate);
  std::vector<bool> above_root(J, false);
  for (int a = skeleton.joints[root].parent; a >= 0; a = skeleton.joints[a].parent) above_root[a] = true;
  // Joint by joint down its columns (the matrix is column-major).
  for (int j = 0; j < J; ++j)
    for (Eigen::Index f = 0; f < positions.rows(); ++f) {
      if (above_root[j]) {
        positions.block<1, 3>(f, 3 * j) = positions.block<1, 3>(0, 3 * j);
      } else if (rigid[j]) {
        const Eigen::Vector3d d = rotated(reference[j], positions.block<1, 3>(f, 3 * j).transpose());
        positions.block<1, 3>(f, 3 * j) =
            positions.block<1, 3>(f, 3 * skeleton.joints[j].parent) + lengths[j] * d.transpose();
      } else if (skeleton.joints[j].parent >= 0 && lengths[j] <= kZeroBoneLength) {
        positions.block<1, 3>(f, 3 * j) = positions.block<1, 3>(f, 3 * skeleton.joints[j].parent);
      }
    }
  return positions;
}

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

std::vector<int> levels_of(const std::vector<Take>& takes, const EmotionScale& scale) {
  std::vector<int> levels;
  for (const auto& t : takes) levels.push_back(scale.level(t.style));
  return levels;
}

std::string channel_list(const Joint& joint) {
  std::string s;
  for (Channel c : joint.channels) s += (s.empty() ? "" : " ") + std::string(channel_name(c));
  return s;
}

}  // namespace

const char* ranker_input_name(RankerInput input) {
  switch (input) {
    case RankerInput::MotionVector: return "motion vector";
    case RankerInput::MotionVectorAndStatistics: return "motion vector + statistics";
    case RankerInput::Statistics: return "statistics";
  }
  return "";
}

const char* tempo_target_name(TempoTarget target) {
  switch (target) {
    case TempoTarget::MeanJointSpeed: return "mean joint speed";
    case TempoTarget::Duration: return "duration";
    case TempoTarget::MeanWristSpeed: return "mean wrist speed";
  }
  return "";
}

const char* ranker_scaling_name(RankerScaling scaling) {
  switch (scaling) {
    case RankerScaling::Global: return "global";
    case RankerScaling::PerActionZScore: return "per-action z-score";
    case RankerScaling::Chosen: return "chosen";
  }
  return "";
}

namespace {
// [motion vector, statistics] with either part left out as `input` says.
Vector ranker_row(RankerInput input, const Vector& motion_vector, const Motion& m, int root) {
  if (input == RankerInput::MotionVector) return motion_vector;
  const Vector stats = motion_statistics(m.positions, m.frame_rate, root);
  if (input == RankerInput::Statistics) return stats;
  Vector row(motion_vector.size() + stats.size());
  row << motion_vector, stats;
  return row;
}

bool parse_tempo_target(const std::string& name, TempoTarget* out) {
  for (TempoTarget t : kTempoTargets)
    if (name == tempo_target_name(t)) return *out = t, true;
  return false;
}

bool parse_ranker_input(const std::string& name, RankerInput* out) {
  for (RankerInput i : {RankerInput::MotionVector, RankerInput::MotionVectorAndStatistics, RankerInput::Statistics})
    if (name == ranker_input_name(i)) return *out = i, true;
  return false;
}
}  // namespace

Vector MotionModel::ranker_features(const Motion& normalized) const {
  Vector vector;
  if (ranker_input != RankerInput::Statistics) {
    const auto keys = select_keyframes(normalized.positions, keyframes);
    if (static_cast<int>(keys.size()) != keyframes)
      throw InvalidArgument("motion too short: " + std::to_string(normalized.frame_count()) + " frames, needs " +
                                  std::to_string(keyframes));
    vector = motion_vector(keyframe_features(normalized.positions, keys, normalized.frame_rate, root_joint),
                           use_pca ? &pca : nullptr);
  }
  return ranker_row(ranker_input, vector, normalized, root_joint);
}

double MotionModel::strength(const Motion& normalized) const {
  return (ranker.score(ranker_features(normalized)) - neutral_score) / (strongest_score - neutral_score);
}

namespace {
// `regressor`'s motion vector at `s`, held at the ends of m's training strengths beyond them.
Vector held_vector(const MotionModel& m, const emotune::StrengthRegressor& regressor, double s) {
  return regressor.predict(std::clamp(s, m.min_training_strength, m.max_training_strength));
}
}  // namespace

Vector MotionModel::motion_vector_at(double s) const {
  if (!(s >= kMinStrength && s <= kMaxStrength)) {
    std::ostringstream msg;
    msg << "strength " << s << " is outside [" << kMinStrength << ", " << kMaxStrength
        << "] (0 = neutral, 1 = the mean of the strongest class, '" << emotion << "')";
    throw std::out_of_range(msg.str());
  }
  return held_vector(*this, regressor, s);
}

namespace {
// Per keyframe segment (q values, [k] for the segment ending at keyframe k; 1 where no
// frame is too fast): 1.05 x the largest ratio of a joint's speed between two frames
// within it to max_speed, where that exceeds 1.
Vector segment_speed_excess(const Matrix& positions, const Vector& key_times, double frame_rate, double max_speed) {
  const Eigen::Index q = key_times.size();
  Vector excess = Vector::Ones(q);
  for (Eigen::Index f = 0; f + 1 < positions.rows(); ++f) {
    double fastest = 0.0;
    for (Eigen::Index j = 0; j < positions.cols() / 3; ++j)
      fastest = std::max(fastest, (positions.block<1, 3>(f + 1, 3 * j) - positions.block<1, 3>(f, 3 * j)).norm());
    const double ratio = fastest * frame_rate / max_speed;
    if (ratio <= 1.0) continue;
    const double t = (f + 0.5) / frame_rate;
    Eigen::Index k = 1;
    while (k + 1 < q && key_times[k] < t) ++k;
    excess[k] = std::max(excess[k], 1.05 * ratio);
  }
  return excess;
}

// MotionModel::decode of one motion vector on `basis`, timed to `target`; `whole_body`
// false where only the root's path and the timing are used (the feet are not kept above
// the floor then: that moves no root).
Motion decode_vector(const MotionModel& model, const Vector& vector, const emotune::Pca* basis, TempoTarget tempo_target,
                     double tempo_value, const DetailDonor* donor, bool whole_body) {
  // The model's settings under the names the member function used before it had two bases.
  const auto& [keyframes, skeleton, frame_rate, metres_per_unit, bone_lengths, rigid, root_joint, max_joint_speed] =
      std::tie(model.keyframes, model.skeleton, model.frame_rate, model.metres_per_unit, model.bone_lengths, model.rigid,
               model.root_joint, model.max_joint_speed);
  Matrix features = keyframe_features_from_vector(vector, keyframes, basis);
  // A segment's average joint speed (relative to the root) stays under 2/3 of the fastest
  // joint seen in training: an eased cubic segment peaks at about 1.5 x its average.
  Vector durations =
      keyframe_durations(features, 1.0 / frame_rate, root_joint, max_joint_speed > 0 ? max_joint_speed / 1.5 : 1e9);
  const Eigen::Index velocity = features.cols() / 2 + 3 * root_joint;  // the root's x velocity column
  Motion m;
  m.skeleton = skeleton;
  m.frame_rate = frame_rate;
  m.metres_per_unit = metres_per_unit;
  if (tempo_value > 0) {
    // Uniform time scaling keeps every path and multiplies every speed alike; the root
    // covers the same ground in the new time. The duration needs no frames: it is the
    // sum of the segments.
    double now = durations.tail(keyframes - 1).sum();
    if (tempo_target != TempoTarget::Duration) {
      m.positions = frames_on_skeleton(skeleton, bone_lengths, rigid, root_joint,
                                       place_keyframes(features, durations, root_joint), frame_rate);
      now = timing(m, tempo_target);
    }
    if (now > 0) {
      // factor > 1 plays faster
      const double factor = tempo_target != TempoTarget::Duration ? tempo_value / now : now / tempo_value;
      durations = (durations / factor).cwiseMax(1.0 / frame_rate);
      features.col(velocity) *= factor;
      features.col(velocity + 2) *= factor;
    }
  }
  Matrix positions;
  DecodedKeyframes keys;
  for (int pass = 0;; ++pass) {
    keys = place_keyframes(features, durations, root_joint);
    positions = frames_on_skeleton(skeleton, bone_lengths, rigid, root_joint, keys, frame_rate);
    if (!(max_joint_speed > 0) || pass == kMaxSpeedPasses) break;
    // Where a frame still moves a joint faster than any training take did (a spline
    // overshooting a short segment, a limb turning fast), slow its segment down by as much.
    const Vector stretch = segment_speed_excess(positions, keys.times, frame_rate, max_joint_speed);
    if (stretch.maxCoeff() <= 1.0) break;
    // A slower segment covers the same ground: the root's velocity slows with it.
    durations = durations.cwiseProduct(stretch);
    features.col(velocity) = features.col(velocity).cwiseQuotient(stretch);
    features.col(velocity + 2) = features.col(velocity + 2).cwiseQuotient(stretch);
  }
  if (donor) {
    // The detail on the timing as it is: where it outruns the training speed, its segment's
    // amplitude shrinks by as much (slowing the segment instead made the strongest waves
    // longer than the normal ones, against the data).
    Vector amplitude = Vector::Ones(keyframes);
    for (int pass = 0;; ++pass) {
      Matrix detailed = positions;
      add_detail(detailed, keys.times, frame_rate, *donor, model.detail.gain, &amplitude);
      restore_bone_lengths(detailed, skeleton, bone_lengths, rigid);
      const Vector excess = max_joint_speed > 0 && pass < kMaxSpeedPasses
                                ? segment_speed_excess(detailed, keys.times, frame_rate, max_joint_speed)
                                : Vector::Ones(keyframes);
      if (excess.maxCoeff() <= 1.0) {
        positions.swap(detailed);
        break;
      }
      amplitude = amplitude.cwiseQuotient(excess);
    }
  }
  if (model.feet_above_floor && whole_body) keep_feet_above_floor(positions, find_legs(skeleton), model.floor_height);
  positions /= metres_per_unit;
  m.positions = std::move(positions);
  return m;
}
}  // namespace

Motion MotionModel::decode(const Vector& vector, double tempo_value, const Vector* pose_vector,
                           const DetailDonor* donor, bool plant_feet) const {
  Motion travel = decode_vector(*this, vector, use_pca ? &pca : nullptr, tempo_target, tempo_value,
                                pose_vector ? nullptr : donor, !pose_vector);
  if (!pose_vector) {
    if (feet_above_floor && plant_feet) plant_walking_feet(travel, root_joint, floor_height, max_joint_speed);
    return travel;
  }
  Motion posed =
      decode_vector(*this, *pose_vector, use_pca ? &pose_pca : nullptr, TempoTarget::Duration, travel.duration(), donor,
                    true);
  // The travel's root path, linearly resampled to the posed frames (the same duration but
  // where the speed limit slowed a posed segment), under the posed root-relative poses.
  const Eigen::Index n = posed.positions.rows(), from = travel.positions.rows();
  Matrix positions = root_relative_poses(posed.positions, root_joint);
  for (Eigen::Index f = 0; f < n; ++f) {
    const double u = n > 1 ? static_cast<double>(f) * (from - 1) / (n - 1) : 0.0;
    const Eigen::Index a = std::min(static_cast<Eigen::Index>(u), from - 1), b = std::min(a + 1, from - 1);
    const double x = (1 - (u - a)) * travel.positions(a, 3 * root_joint) + (u - a) * travel.positions(b, 3 * root_joint);
    const double z =
        (1 - (u - a)) * travel.positions(a, 3 * root_joint + 2) + (u - a) * travel.positions(b, 3 * root_joint + 2);
    for (int j = 0; j < skeleton.joint_count(); ++j) positions(f, 3 * j) += x, positions(f, 3 * j + 2) += z;
  }
  posed.positions = std::move(positions);
  if (feet_above_floor && plant_feet) plant_walking_feet(posed, root_joint, floor_height, max_joint_speed);
  return posed;
}

const char* keyframes_name(const MotionModel& model) {
  return model.registered_poses ? "registered poses" : model.keyframes_registered ? "registered" : "per take";
}

std::string MotionModel::beyond_training_note(double strength) const {
  const double nearest = std::clamp(strength, min_training_strength, max_training_strength);
  if (nearest == strength) return {};
  std::ostringstream note;
  note.setf(std::ios::fixed);
  note.precision(2);
  note << "beyond the training strengths " << min_training_strength << ".." << max_training_strength << ": ";
  if (tempo_held)
    note << "the motion is the one at " << nearest;
  else
    note << "the poses are those at " << nearest << ", the timing " << strength << "'s";
  return note.str();
}

double MotionModel::tempo_at(double s) const {
  if (tempo_held) s = std::clamp(s, min_training_strength, max_training_strength);
  return tempo.output_dimension() == 1 ? std::exp(tempo.predict(s)[0]) : 0.0;
}

Motion MotionModel::synthesize(double s) const {
  motion_vector_at(s);  // the range check
  return synthesize_unchecked(s);
}

Motion MotionModel::synthesize_unchecked(double s) const {
  const Vector poses = registered_poses ? held_vector(*this, pose_regressor, s) : Vector();
  return decode(held_vector(*this, regressor, s), tempo_at(s), registered_poses ? &poses : nullptr, detail.nearest(s));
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
    const Vector row = ranker_row(ranker_input, vectors.row(i).transpose(), m, moving_root(m));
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
// Mean speed of the joints about the root's horizontal position (m/s; metres in): how much
// the limbs move, whatever the travel.
double mean_limb_speed(const Motion& motion, int root) {
  Motion relative = motion;
  relative.positions = root_relative_poses(motion.positions, root);
  const Matrix speeds = joint_speeds(relative);
  return speeds.size() > 0 ? speeds.mean() : 0.0;
}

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

int fit_tempo(MotionModel& model, const Vector& strengths, const Matrix& own_vectors, const std::vector<Take>& takes,
              const std::vector<int>& own, const std::vector<int>& levels, int neutral, int strongest) {
  const Eigen::Index n = own_vectors.rows();
  constexpr int kTargets = static_cast<int>(std::size(kTempoTargets));
  Matrix decoded_timing[kTargets];
  for (auto& t : decoded_timing) t.resize(n, 1);
  for (Eigen::Index k = 0; k < n; ++k) {
    Motion decoded = model.decode(own_vectors.row(k).transpose(), 0.0, nullptr, nullptr, /*plant_feet=*/false);
    decoded.positions *= model.metres_per_unit;
    for (TempoTarget target : kTempoTargets) decoded_timing[static_cast<int>(target)](k, 0) = log_timing(decoded, target);
  }
  const double wrist_direction = data_direction(takes, own, levels, neutral, strongest, mean_wrist_speed);
  const double duration_direction =
      data_direction(takes, own, levels, neutral, strongest, [](const Motion& m) { return m.duration(); });
  model.tempo_held = wrist_direction == duration_direction;
  int best = -1, best_monotone = -1;
  double best_error = 0.0;
  for (TempoTarget target : kTempoTargets) {
    model.tempo_target = target;
    model.tempo = emotune::LinearRegressorTrainer{}.train(strengths, decoded_timing[static_cast<int>(target)]);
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
  model.tempo_target = kTempoTargets[best];
  model.tempo = emotune::LinearRegressorTrainer{}.train(strengths, decoded_timing[best]);
  return best_monotone;
}
}  // namespace

namespace {
// The detail donors of `model` (complete but for them): per class level of the `own`
// takes, `per_class` takes evenly spread over the class's strengths, each one's residual
// against the decoder's frames through its keyframes (`keys` per own take; per-take
// keyframes when empty).
MotionDetail detail_of(const MotionModel& model, const std::vector<Take>& takes, const std::vector<int>& own,
                       const Vector& strengths, const std::vector<int>& levels, const std::vector<std::vector<int>>& keys,
                       int per_class) {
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
  std::stable_sort(detail.donors.begin(), detail.donors.end(),
                   [](const DetailDonor& a, const DetailDonor& b) { return a.strength < b.strength; });
  return detail;
}
}  // namespace

namespace {
// MotionModelTrainer::detail_gains' choice for the `own` takes of one action (see there):
// 0 when no gain wins by kDetailGainFloor or no halving holds every class in both halves.
// The half models learn from the keyframes `model` chose (choosing again costs twice the time).
double cross_validated_detail_gain(const MotionModelTrainer& trainer, const MotionModel& model,
                                   const std::vector<Take>& takes, const std::vector<Matrix>& features,
                                   const EmotionScale& scale, const std::vector<int>& own) {
  std::vector<Take> action_takes;
  for (int i : own) action_takes.push_back(takes[i]);
  MotionModelTrainer inner = trainer;
  inner.detail_gains = {1.0};
  using Choice = MotionModelTrainer::KeyframeChoice;
  inner.keyframe_choice =
      model.registered_poses ? Choice::RegisteredPoses : model.keyframes_registered ? Choice::Registered : Choice::PerTake;
  std::vector<double> gains = {0.0};
  gains.insert(gains.end(), trainer.detail_gains.begin(), trainer.detail_gains.end());
  std::vector<double> error(gains.size(), 0.0);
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
  }
  std::size_t best = 0;
  for (std::size_t g = 1; g < gains.size(); ++g)
    if (error[g] < error[best]) best = g;
  return error[best] < (1.0 - kDetailGainFloor) * error[0] ? gains[best] : 0.0;
}
}  // namespace

MotionModel MotionModelTrainer::train(const std::vector<Take>& takes, const std::vector<Matrix>& features,
                                      const EmotionScale& scale, const std::string& action,
                                      const std::vector<int>& ranker_takes, const std::string& ranker_scope,
                                      Times* times) const {
  const std::vector<int> all_levels = levels_of(takes, scale);
  std::vector<int> ranked, ranked_levels, own;
  for (int i : ranker_takes)
    if (all_levels[i] >= 0) ranked.push_back(i), ranked_levels.push_back(all_levels[i]);
  for (int i = 0; i < static_cast<int>(takes.size()); ++i)
    if (takes[i].action == action && all_levels[i] >= 0) own.push_back(i);
  const int neutral = scale.level(scale.neutral), strongest = static_cast<int>(scale.levels.size()) - 1;
  int neutral_count = 0, strongest_count = 0;
  for (int i : own) neutral_count += all_levels[i] == neutral, strongest_count += all_levels[i] == strongest;
  if (neutral_count == 0 || strongest_count == 0)
    throw InvalidArgument("action '" + action + "' has no '" + scale.neutral + "' or no '" + scale.strongest() +
                                "' take: cannot train the " + scale.name + " model");

  MotionModel model;
  model.action = action;
  model.emotion = scale.name;
  model.ranker_scope = ranker_scope;
  model.keyframes = keyframes;
  model.use_pca = pca_components > 0;
  model.ranker_input = ranker_input;
  const auto ranker_start = std::chrono::steady_clock::now();
  // The PCA shapes the regressor's output: fitted on the action's own takes, unless a pooled
  // ranker scores motion vectors, which then need one basis for every action (a basis
  // fitted on all actions spends its components on how they differ: held-out synthesis
  // of run 28.7 cm against 21.1 with its own).
  model.pca = fit_pca(features, ranker_input == RankerInput::Statistics ? own : ranked);
  const emotune::Pca* pca = model.use_pca ? &model.pca : nullptr;
  MotionModelTrainer resolved = *this;
  if (ranker_scope != "pooled") resolved.ranker_scaling = RankerScaling::Global;
  if (resolved.ranker_scaling == RankerScaling::Chosen)
    resolved.ranker_scaling = choose_ranker_scaling(takes, features, scale, *this, ranked);
  ActionScales scales;
  model.ranker = train_ranker(resolved.scaled_ranking_vectors(takes, features, ranked, pca, &scales), ranked_levels);
  if (model.ranker.weights.size() == 0)
    throw InvalidArgument("action '" + action + "': no ordered pair to train the " + scale.name + " ranker");
  // Scores on this action's own scale; its mean shift is a constant, which the strength
  // units (neutral and strongest class means) cancel.
  if (resolved.ranker_scaling == RankerScaling::PerActionZScore)
    model.ranker.weights = model.ranker.weights.cwiseQuotient(scales.scale.at(action));

  if (times) times->ranker = std::chrono::duration<double>(std::chrono::steady_clock::now() - ranker_start).count();
  const Matrix own_vectors = motion_vectors(features, own, pca);
  const Vector own_scores = model.ranker.score(ranking_vectors(takes, features, own, pca));
  double neutral_sum = 0, strongest_sum = 0;
  for (std::size_t k = 0; k < own.size(); ++k) {
    if (all_levels[own[k]] == neutral) neutral_sum += own_scores[k];
    if (all_levels[own[k]] == strongest) strongest_sum += own_scores[k];
  }
  if (resolved.ranker_scaling == RankerScaling::PerActionZScore) {  // the score statistics on the folded weights
    model.ranker.score_mean = own_scores.mean();
    model.ranker.score_std = std::max(std::sqrt((own_scores.array() - own_scores.mean()).square().mean()), 1e-12);
  }
  model.neutral_score = neutral_sum / neutral_count;
  model.strongest_score = strongest_sum / strongest_count;
  if (!(model.strongest_score > model.neutral_score))
    throw InvalidArgument("action '" + action + "': the " + scale.name + " ranker scores '" + scale.strongest() +
                                "' takes no higher than '" + scale.neutral + "' ones");
  const Vector strengths =
      (own_scores.array() - model.neutral_score) / (model.strongest_score - model.neutral_score);
  model.min_training_strength = strengths.minCoeff();
  model.max_training_strength = strengths.maxCoeff();
  const Take& first = takes[own.front()];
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
  model.feet_above_floor = !legs.empty();
  model.floor_height = std::numeric_limits<double>::infinity();
  for (int i : own) {
    model.floor_height = std::min(model.floor_height, lowest_foot_height(takes[i].motion.positions, legs));
    model.bone_lengths += median_bone_lengths(takes[i].motion) / static_cast<double>(own.size());
    const Matrix speeds = joint_speeds(takes[i].motion);
    if (speeds.size() > 0) model.max_joint_speed = std::max(model.max_joint_speed, speeds.maxCoeff());
  }
  if (!model.feet_above_floor) model.floor_height = 0.0;

  const auto regressor_start = std::chrono::steady_clock::now();
  std::vector<int> own_levels;
  for (int i : own) own_levels.push_back(all_levels[i]);
  // The regressor and the tempo on the given keyframe features of the own takes (a PCA
  // refitted on them when asked); returns fit_tempo's monotone count.
  std::vector<int> in_order(own.size());
  std::iota(in_order.begin(), in_order.end(), 0);
  auto fit_regressor = [&](const Matrix& own_vectors) {
    emotune::MlpRegressorTrainer mlp = regressor;
    if (!weight_decays.empty() && static_cast<int>(own.size()) >= min_samples_for_mlp)
      mlp.weight_decay =
          cross_validated_weight_decay(regressor, weight_decays, regressor_folds, strengths, own_vectors, own_levels);
    return emotune::train_strength_regressor(strengths, own_vectors, mlp, min_samples_for_mlp);
  };
  auto fit_synthesis = [&](MotionModel& m, const std::vector<Matrix>& own_features, bool refit_pca) {
    if (refit_pca) m.pca = fit_pca(own_features, in_order);
    const Matrix own_vectors = motion_vectors(own_features, in_order, m.use_pca ? &m.pca : nullptr);
    m.regressor = fit_regressor(own_vectors);
    return fit_tempo(m, strengths, own_vectors, takes, own, own_levels, neutral, strongest);
  };
  std::vector<Matrix> own_features;
  for (int i : own) own_features.push_back(features[i]);
  // Registered keyframes only where the ranker does not score motion vectors (its
  // keyframes stay per take).
  const bool can_register = ranker_input == RankerInput::Statistics && keyframe_choice != KeyframeChoice::PerTake;
  const std::vector<Matrix> registered_own = can_register ? registered_features(takes, own) : std::vector<Matrix>{};
  // Per-take travel and timing, registered root-relative poses; returns fit_tempo's count.
  // The tempo is fitted with the poses in place: they set the wrist speed it is chosen by.
  auto fit_registered_poses = [&](MotionModel& m) {
    m.registered_poses = true;
    if (m.use_pca) m.pose_pca = fit_pca(registered_own, in_order);
    m.pose_regressor = fit_regressor(motion_vectors(registered_own, in_order, m.use_pca ? &m.pose_pca : nullptr));
    return fit_synthesis(m, own_features, false);
  };
  if (keyframe_choice == KeyframeChoice::RegisteredPoses && can_register) {
    fit_registered_poses(model);
  } else {
    const int per_take = fit_synthesis(model, own_features, false);
    int chosen = per_take;
    if (can_register) {
      // Registered keyframes are kept when their synthesis follows the data better. On
      // ties the per-take keyframes stay: registered ones cost held-out synthesis error
      // (energy run 24.2 cm against 21.0 on split 1, docs/design/registered-poses.md).
      const MotionModel per_take_model = model;
      MotionModel registered = model;
      registered.keyframes_registered = true;
      const int monotone = fit_synthesis(registered, registered_own, true);
      if (keyframe_choice == KeyframeChoice::Registered || monotone > per_take)
        model = std::move(registered), chosen = monotone;
      // Registered poses on the per-take travel for actions that travel, where the limbs
      // of the synthesis move as much as the takes' limbs do, strength staying as
      // monotone: a blend of per-take keyframes averages out-of-phase steps away, and the
      // figure glides (energy walk toe peak 1.5-1.9 m/s against 4.1-5.0 in the takes). In
      // place (wave, bow) there is no glide to mend, and registered poses cost held-out
      // error (energy wave 4.19 against 4.05 cm, split 1).
      if (keyframe_choice == KeyframeChoice::Chosen &&
          mean_travel_speed(takes, own, model.root_joint) >= kMinTravelSpeedForRegisteredPoses) {
        MotionModel poses = per_take_model;
        const int monotone_poses = fit_registered_poses(poses);
        if (monotone_poses >= chosen && limb_speed_error(poses, strengths, takes, own) <
                                            limb_speed_error(model, strengths, takes, own) - kLimbSpeedErrorFloor)
          model = std::move(poses);
      }
    }
  }
  if (detail_donors_per_class > 0) {
    // Residuals on the keyframes the poses were learned from (registered ones are computed
    // again here: cheaper than threading them out of the choice above).
    const bool registered = model.keyframes_registered || model.registered_poses;
    const std::vector<std::vector<int>> keys =
        registered ? registered_keyframe_indices(takes, own) : std::vector<std::vector<int>>{};
    model.detail = detail_of(model, takes, own, strengths, own_levels, keys, detail_donors_per_class);
    model.detail.gain = detail_gains.size() == 1 ? detail_gains.front()
                                                 : cross_validated_detail_gain(*this, model, takes, features, scale, own);
    if (model.detail.gain == 0.0) model.detail = {};
  }
  if (times)
    times->regressor = std::chrono::duration<double>(std::chrono::steady_clock::now() - regressor_start).count();
  return model;
}

namespace {
// The detail with its residuals in whole millimetres (what detail_donor keeps): a quarter
// of the text of 17-digit doubles.
void write_detail(cv::FileStorage& fs, const MotionDetail& detail) {
  fs << "detail_gain" << detail.gain << "detail_donors" << "[";
  for (const DetailDonor& d : detail.donors) {
    fs << "{" << "strength" << d.strength;
    emotune::write_vector(fs, "key_times", d.key_times);
    const Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor> mm = (d.residual * 1000.0).array().round();
    fs << "residual_mm" << "{" << "rows" << static_cast<int>(mm.rows()) << "cols" << static_cast<int>(mm.cols()) << "data"
       << "[:";
    for (Eigen::Index i = 0; i < mm.size(); ++i) fs << static_cast<int>(mm.data()[i]);
    fs << "]" << "}" << "}";
  }
  fs << "]";
}

MotionDetail read_detail(const emotune::ModelReader& r) {
  MotionDetail detail;
  detail.gain = r.real("detail_gain");
  if (detail.gain < 0) r.fail("detail_gain", "must not be negative");
  const emotune::ModelReader donors = r.child("detail_donors");
  for (int d = 0; d < donors.size(); ++d) {
    const emotune::ModelReader e = donors.element(d);
    DetailDonor donor;
    donor.strength = e.real("strength");
    donor.key_times = e.vector("key_times");
    for (Eigen::Index k = 1; k < donor.key_times.size(); ++k)
      if (!(donor.key_times[k] > donor.key_times[k - 1])) e.fail("key_times", "must increase");
    if (donor.key_times.size() > 0 && donor.key_times[0] != 0.0) e.fail("key_times", "must start at 0");
    donor.residual = e.matrix("residual_mm") / 1000.0;
    if (donor.residual.rows() == 0) e.fail("residual_mm", "no frames");
    if (!detail.donors.empty() && donor.strength < detail.donors.back().strength)
      e.fail("strength", "donors must come in increasing strength");
    detail.donors.push_back(std::move(donor));
  }
  return detail;
}
}  // namespace

void save_motion_model(const std::string& path, const MotionModel& m) {
  emotune::save_model_file(path, kModelFormat, kModelVersion, [&](cv::FileStorage& fs) {
    fs << "action" << m.action << "emotion" << m.emotion << "ranker_scope" << m.ranker_scope
       << "keyframes" << m.keyframes << "root_joint" << m.root_joint << "use_pca" << (m.use_pca ? 1 : 0)
       << "ranker_input" << ranker_input_name(m.ranker_input);
    if (m.use_pca) emotune::write_pca(fs, "pca", m.pca);
    emotune::write_ranker(fs, "ranker", m.ranker);
    fs << "neutral_score" << m.neutral_score << "strongest_score" << m.strongest_score
       << "min_training_strength" << m.min_training_strength << "max_training_strength" << m.max_training_strength;
    emotune::write_regressor(fs, "regressor", m.regressor);
    fs << "tempo_target" << tempo_target_name(m.tempo_target);
    emotune::write_regressor(fs, "tempo", m.tempo);
    fs << "tempo_held" << (m.tempo_held ? 1 : 0) << "keyframes_registered" << (m.keyframes_registered ? 1 : 0);
    fs << "registered_poses" << (m.registered_poses ? 1 : 0);
    if (m.registered_poses) {
      if (m.use_pca) emotune::write_pca(fs, "pose_pca", m.pose_pca);
      emotune::write_regressor(fs, "pose_regressor", m.pose_regressor);
    }
    fs << "frame_rate" << m.frame_rate << "metres_per_unit" << m.metres_per_unit << "max_joint_speed"
       << m.max_joint_speed;
    fs << "feet_above_floor" << (m.feet_above_floor ? 1 : 0) << "floor_height" << m.floor_height;
    write_detail(fs, m.detail);
    emotune::write_vector(fs, "bone_lengths", m.bone_lengths);
    Vector rigid(m.rigid.size());
    for (std::size_t j = 0; j < m.rigid.size(); ++j) rigid[j] = m.rigid[j] ? 1.0 : 0.0;
    emotune::write_vector(fs, "rigid", rigid);
    fs << "joints" << "[";
    for (const auto& joint : m.skeleton.joints) {
      fs << "{" << "name" << joint.name << "parent" << joint.parent;
      emotune::write_vector(fs, "offset", joint.offset);
      fs << "channels" << channel_list(joint);
      Vector ends(3 * joint.end_sites.size());
      for (std::size_t e = 0; e < joint.end_sites.size(); ++e) ends.segment<3>(3 * e) = joint.end_sites[e];
      emotune::write_vector(fs, "end_sites", ends);
      fs << "}";
    }
    fs << "]";
  });
}

namespace {

MotionModelNames read_names(const emotune::ModelReader& r) {
  MotionModelNames names{r.text("action"), r.text("emotion"), r.text("ranker_scope")};
  if (!find_emotion_scale(names.emotion)) r.fail("emotion", "unknown emotion '" + names.emotion + "'");
  return names;
}

MotionModel read_motion_model(const emotune::ModelReader& r, int version) {
  MotionModel m;
  MotionModelNames names = read_names(r);
  m.action = std::move(names.action);
  m.emotion = std::move(names.emotion);
  m.ranker_scope = std::move(names.ranker_scope);
  m.keyframes = r.integer("keyframes");
  if (m.keyframes < 2) r.fail("keyframes", "must be at least 2");
  m.root_joint = r.integer("root_joint");
  m.use_pca = r.integer("use_pca") != 0;
  const std::string input = r.text("ranker_input");
  if (!parse_ranker_input(input, &m.ranker_input)) r.fail("ranker_input", "unknown ranker input '" + input + "'");
  if (m.use_pca) m.pca = emotune::read_pca(r.child("pca"));
  m.ranker = emotune::read_ranker(r.child("ranker"));
  m.neutral_score = r.real("neutral_score");
  m.strongest_score = r.real("strongest_score");
  if (!(m.strongest_score > m.neutral_score)) r.fail("strongest_score", "must exceed neutral_score");
  m.min_training_strength = r.real("min_training_strength");
  m.max_training_strength = r.real("max_training_strength");
  if (m.max_training_strength < m.min_training_strength) r.fail("max_training_strength", "below min_training_strength");
  m.regressor = emotune::read_regressor(r.child("regressor"));
  if (version >= 2) {  // version 1 had no tempo: its motions keep Eq. 2's timing
    const std::string target = r.text("tempo_target");
    if (!parse_tempo_target(target, &m.tempo_target)) r.fail("tempo_target", "unknown tempo target '" + target + "'");
    m.tempo = emotune::read_regressor(r.child("tempo"));
    if (m.tempo.output_dimension() != 1) r.fail("tempo", "must map a strength to one value");
  }
  if (version >= 3) {  // earlier files: the tempo extrapolates, keyframes per take
    m.tempo_held = r.integer("tempo_held") != 0;
    m.keyframes_registered = r.integer("keyframes_registered") != 0;
  }
  if (version >= 4) m.registered_poses = r.integer("registered_poses") != 0;
  if (m.registered_poses) {
    if (m.use_pca) m.pose_pca = emotune::read_pca(r.child("pose_pca"));
    m.pose_regressor = emotune::read_regressor(r.child("pose_regressor"));
  }
  m.frame_rate = r.real("frame_rate");
  if (!(m.frame_rate > 0)) r.fail("frame_rate", "must be positive");
  m.metres_per_unit = r.real("metres_per_unit");
  if (!(m.metres_per_unit > 0)) r.fail("metres_per_unit", "must be positive");
  m.max_joint_speed = r.real("max_joint_speed");
  if (version >= 5) {  // earlier files: feet as decoded
    m.feet_above_floor = r.integer("feet_above_floor") != 0;
    m.floor_height = r.real("floor_height");
  }
  if (version >= 6) m.detail = read_detail(r);  // earlier files: no detail
  const emotune::ModelReader joints = r.child("joints");
  for (int j = 0; j < joints.size(); ++j) {
    const emotune::ModelReader e = joints.element(j);
    Joint joint;
    joint.name = e.text("name");
    joint.parent = e.integer("parent");
    if (joint.parent >= j || (j > 0 && joint.parent < 0) || (j == 0 && joint.parent != -1))
      e.fail("parent", "must name an earlier joint (the root: -1)");
    joint.offset = e.vector("offset", 3);
    std::istringstream names(e.text("channels"));
    for (std::string name; names >> name;) {
      Channel c;
      if (!parse_channel(name, &c)) e.fail("channels", "unknown channel '" + name + "'");
      joint.channels.push_back(c);
    }
    const Vector ends = e.vector("end_sites");
    if (ends.size() % 3 != 0) e.fail("end_sites", "needs 3 values per end site");
    for (Eigen::Index k = 0; k + 2 < ends.size(); k += 3) joint.end_sites.push_back(ends.segment<3>(k));
    m.skeleton.joints.push_back(std::move(joint));
  }
  const int J = m.skeleton.joint_count();
  if (J == 0) r.fail("joints", "no joints");
  m.bone_lengths = r.vector("bone_lengths", J);
  if (m.root_joint < 0 || m.root_joint >= J) r.fail("root_joint", "not a joint index");
  const Vector rigid = r.vector("rigid", J);
  for (int j = 0; j < J; ++j) m.rigid.push_back(rigid[j] != 0.0);
  // Sizes as 64-bit: a keyframe count from the file times a width must not wrap.
  const std::int64_t width = m.use_pca ? m.pca.output_dimension() : std::int64_t{6} * J;
  const std::int64_t motion_vector_size = m.keyframes * width;
  const std::int64_t vector_size = m.ranker_input == RankerInput::Statistics ? 0 : motion_vector_size;
  const std::int64_t statistics_size = m.ranker_input == RankerInput::MotionVector ? 0 : std::int64_t{7} * J;
  if (m.ranker.dimension() != vector_size + statistics_size)
    r.fail("ranker", "dimension " + std::to_string(m.ranker.dimension()) + " does not match the " +
                         ranker_input_name(m.ranker_input) + " of " + std::to_string(J) + " joints (" +
                         std::to_string(vector_size + statistics_size) + ")");
  if (m.regressor.output_dimension() != motion_vector_size)
    r.fail("regressor", "output dimension does not match the motion vector");
  if (m.use_pca && m.pca.input_dimension() != 6 * J)
    r.fail("pca", "input dimension does not match 6 x " + std::to_string(J) + " joints");
  if (m.registered_poses && m.use_pca && m.pose_pca.input_dimension() != 6 * J)
    r.fail("pose_pca", "input dimension does not match 6 x " + std::to_string(J) + " joints");
  for (int d = 0; d < static_cast<int>(m.detail.donors.size()); ++d) {
    const DetailDonor& donor = m.detail.donors[d];
    const std::string field = "detail_donors[" + std::to_string(d) + "]";
    if (donor.key_times.size() != m.keyframes) r.fail(field, "needs one key time per keyframe");
    if (donor.residual.cols() != 3 * J) r.fail(field, "residual needs 3 x " + std::to_string(J) + " columns");
    if (donor.key_times[m.keyframes - 1] * m.frame_rate > donor.residual.rows() - 1 + 1e-6)
      r.fail(field, "key times run past the residual's frames");
  }
  if (m.registered_poses &&
      m.pose_regressor.output_dimension() !=
          m.keyframes * (m.use_pca ? m.pose_pca.output_dimension() : std::int64_t{6} * J))
    r.fail("pose_regressor", "output dimension does not match the registered motion vector");
  return m;
}

}  // namespace

MotionModelNames read_motion_model_names(const std::string& path) {
  MotionModelNames names;
  emotune::load_model_header(path, kModelFormat, kModelVersion,
                             [&](const emotune::ModelReader& r, int) { names = read_names(r); });
  return names;
}

MotionModel load_motion_model(const std::string& path) {
  MotionModel m;
  emotune::load_model_file(path, kModelFormat, kModelVersion,
                           [&](const emotune::ModelReader& r, int version) { m = read_motion_model(r, version); });
  return m;
}

MotionModel parse_motion_model(const std::string& text, const std::string& name) {
  MotionModel m;
  emotune::parse_model_text(text, name, kModelFormat, kModelVersion,
                            [&](const emotune::ModelReader& r, int version) { m = read_motion_model(r, version); });
  return m;
}

}  // namespace emotune::motion
