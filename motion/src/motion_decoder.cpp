#include "emotune/motion/motion_decoder.h"

#include <algorithm>
#include <cmath>

#include "emotune/motion/floor_contact.h"
#include "emotune/motion/foot_plants.h"
#include "emotune/motion/keyframe_registration.h"
#include "emotune/motion/motion_exemplars.h"
#include "emotune/motion/motion_metrics.h"

namespace emotune::motion {

namespace {

// Passes of slowing down segments that exceed the training speed (frames_within_speed);
// a few suffice, the cap only bounds the time.
constexpr int kMaxSpeedPasses = 20;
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

}  // namespace

double timing(const Motion& metres, TempoTarget target) {
  if (target == TempoTarget::Duration) return metres.duration();
  if (target == TempoTarget::MeanWristSpeed) return mean_wrist_speed(metres);
  const Matrix speeds = joint_speeds(metres);
  return speeds.size() > 0 ? speeds.mean() : 0.0;
}


// Splining positions would shrink a limb that turns between keyframes (a raised arm
// passes through the shoulder), and so would splining its direction's x, y, z, which whips
// the limb round where that short vector is renormalized (a running arm swinging 120
// degrees in 4 frames: hands at 1.6 x the training speed); a rotation vector from the
// bone's mean direction turns it about an axis at a steady rate.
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

// Keyframe features (q x 6J) and their segment durations (s).
struct TimedKeyframes {
  Matrix features;
  Vector durations;
  Eigen::Index root_velocity = 0;  // the root's x velocity column (z is 2 further)

  // A segment `stretch` times longer covers the same ground: the root's velocity slows
  // with it.
  void slow_down(const Vector& stretch) {
    durations = durations.cwiseProduct(stretch);
    features.col(root_velocity) = features.col(root_velocity).cwiseQuotient(stretch);
    features.col(root_velocity + 2) = features.col(root_velocity + 2).cwiseQuotient(stretch);
  }
};

// Stage 1: the vector's keyframes timed by Eq. 2. A segment's average joint speed (relative
// to the root) stays under 2/3 of the fastest joint seen in training: an eased cubic
// segment peaks at about 1.5 x its average.
TimedKeyframes time_keyframes(const MotionModel& model, const Vector& vector, const emotune::Pca* basis) {
  TimedKeyframes t;
  t.features = keyframe_features_from_vector(vector, model.keyframes, basis);
  t.durations = keyframe_durations(t.features, 1.0 / model.frame_rate, model.root_joint,
                                   model.max_joint_speed > 0 ? model.max_joint_speed / 1.5 : 1e9);
  t.root_velocity = t.features.cols() / 2 + 3 * model.root_joint;
  return t;
}

Matrix spline_frames(const MotionModel& model, const TimedKeyframes& t, DecodedKeyframes* keys) {
  *keys = place_keyframes(t.features, t.durations, model.root_joint);
  return frames_on_skeleton(model.skeleton, model.bone_lengths, model.rigid, model.root_joint, *keys, model.frame_rate);
}

// Stage 2: uniform time scaling to `tempo` (in `target`'s units) keeps every path and
// multiplies every speed alike. The duration needs no frames: it is the sum of the segments.
void rescale_to_tempo(const MotionModel& model, TempoTarget target, double tempo, TimedKeyframes& t) {
  double now = t.durations.tail(model.keyframes - 1).sum();
  if (target != TempoTarget::Duration) {
    Motion m;
    m.skeleton = model.skeleton;
    m.frame_rate = model.frame_rate;
    DecodedKeyframes keys;
    m.positions = spline_frames(model, t, &keys);
    now = timing(m, target);
  }
  if (!(now > 0)) return;
  const double factor = target != TempoTarget::Duration ? tempo / now : now / tempo;  // > 1 plays faster
  t.durations = (t.durations / factor).cwiseMax(1.0 / model.frame_rate);
  t.features.col(t.root_velocity) *= factor;
  t.features.col(t.root_velocity + 2) *= factor;
}

// Stage 3: frames (metres) through the keyframes; where a frame still moves a joint faster
// than any training take did (a spline overshooting a short segment, a limb turning fast),
// its segment is slowed down by as much and the frames rebuilt.
Matrix frames_within_speed(const MotionModel& model, TimedKeyframes& t, DecodedKeyframes* keys) {
  for (int pass = 0;; ++pass) {
    Matrix positions = spline_frames(model, t, keys);
    if (!(model.max_joint_speed > 0) || pass == kMaxSpeedPasses) return positions;
    const Vector stretch = segment_speed_excess(positions, keys->times, model.frame_rate, model.max_joint_speed);
    if (stretch.maxCoeff() <= 1.0) return positions;
    t.slow_down(stretch);
  }
}

// Stage 4: the donor's detail on the timing as it is. Where it outruns the training speed,
// its segment's amplitude shrinks by as much (slowing the segment instead made the
// strongest waves longer than the normal ones, against the data).
void add_detail_within_speed(const MotionModel& model, const DetailDonor& donor, const Vector& key_times,
                             Matrix& positions) {
  Vector amplitude = Vector::Ones(model.keyframes);
  for (int pass = 0;; ++pass) {
    Matrix detailed = positions;
    add_detail(detailed, key_times, model.frame_rate, donor, model.detail.gain * donor.gain, &amplitude);
    restore_bone_lengths(detailed, model.skeleton, model.bone_lengths, model.rigid);
    const Vector excess = model.max_joint_speed > 0 && pass < kMaxSpeedPasses
                              ? segment_speed_excess(detailed, key_times, model.frame_rate, model.max_joint_speed)
                              : Vector::Ones(model.keyframes);
    if (excess.maxCoeff() <= 1.0) {
      positions.swap(detailed);
      return;
    }
    amplitude = amplitude.cwiseQuotient(excess);
  }
}

// Stages 1-5 for one vector on `basis`, timed to `tempo` in `target`'s units; `whole_body`
// false where only the root's path and the timing are used (the feet are not kept above
// the floor then: that moves no root).
Motion decode_vector(const MotionModel& model, const Vector& vector, const emotune::Pca* basis, TempoTarget target,
                     double tempo, const DetailDonor* donor, bool whole_body) {
  TimedKeyframes timed = time_keyframes(model, vector, basis);
  if (tempo > 0) rescale_to_tempo(model, target, tempo, timed);
  DecodedKeyframes keys;
  Matrix positions = frames_within_speed(model, timed, &keys);
  if (donor) add_detail_within_speed(model, *donor, keys.times, positions);
  if (model.floor && whole_body) keep_feet_above_floor(positions, find_legs(model.skeleton), model.floor->height);
  Motion m;
  m.skeleton = model.skeleton;
  m.frame_rate = model.frame_rate;
  m.metres_per_unit = model.metres_per_unit;
  m.positions = positions / model.metres_per_unit;
  return m;
}

// Stage 6: the root-relative poses of `posed` on the root's (x, z) path of `travel`,
// linearly resampled to the posed frames (the same duration but where the speed limit
// slowed a posed segment).
void put_on_travel(const Motion& travel, int root, Motion& posed) {
  const Eigen::Index n = posed.positions.rows(), from = travel.positions.rows();
  Matrix positions = root_relative_poses(posed.positions, root);
  for (Eigen::Index f = 0; f < n; ++f) {
    const double u = n > 1 ? static_cast<double>(f) * (from - 1) / (n - 1) : 0.0;
    const Eigen::Index a = std::min(static_cast<Eigen::Index>(u), from - 1), b = std::min(a + 1, from - 1);
    const double x = (1 - (u - a)) * travel.positions(a, 3 * root) + (u - a) * travel.positions(b, 3 * root);
    const double z = (1 - (u - a)) * travel.positions(a, 3 * root + 2) + (u - a) * travel.positions(b, 3 * root + 2);
    for (int j = 0; j < posed.joint_count(); ++j) positions(f, 3 * j) += x, positions(f, 3 * j + 2) += z;
  }
  posed.positions = std::move(positions);
}
}  // namespace

Motion decode(const MotionModel& model, const Vector& vector, const DecodeOptions& options) {
  const emotune::Pca* basis = model.use_pca ? &model.pca : nullptr;
  Motion motion = decode_vector(model, vector, basis, model.tempo.target, options.tempo,
                                options.pose_vector ? nullptr : options.donor, !options.pose_vector);
  if (options.pose_vector) {
    const emotune::Pca* pose_basis = model.use_pca && model.registered_poses ? &model.registered_poses->pca : nullptr;
    Motion posed = decode_vector(model, *options.pose_vector, pose_basis, TempoTarget::Duration, motion.duration(),
                                 options.donor, true);
    put_on_travel(motion, model.root_joint, posed);
    motion = std::move(posed);
  }
  if (model.floor && options.plant_feet)
    plant_walking_feet(motion, model.root_joint, model.floor->height, model.max_joint_speed);
  return motion;
}

namespace {
// `positions` (metres) as a motion of the model's skeleton and rate.
Motion in_metres(const MotionModel& model, const Matrix& positions) {
  Motion m;
  m.skeleton = model.skeleton;
  m.frame_rate = model.frame_rate;
  m.metres_per_unit = 1.0;
  m.positions = positions;
  return m;
}

double peak_joint_speed(const MotionModel& model, const Matrix& positions) {
  const Matrix speeds = joint_speeds(in_metres(model, positions));
  return speeds.size() > 0 ? speeds.maxCoeff() : 0.0;
}

// How many times faster the blend `positions` at `strength` plays so that its timing (in
// the tempo's units) is the motion's at `reference` times the tempo's ratio between the
// two strengths; 1 without a tempo.
double rate_to_tempo(const MotionModel& model, const Matrix& positions, double strength, double reference) {
  const double at_reference = model.tempo_at(reference), at = model.tempo_at(strength);
  if (!(at_reference > 0) || !(at > 0)) return 1.0;
  const TempoTarget target = model.tempo.target;
  const double now = timing(in_metres(model, positions), target);
  const double wanted = timing(in_metres(model, blend_exemplars(model.exemplars, reference)), target) * at / at_reference;
  if (!(now > 0) || !(wanted > 0)) return 1.0;
  return target == TempoTarget::Duration ? now / wanted : wanted / now;
}
}  // namespace

Motion decode_exemplars(const MotionModel& model, double strength) {
  Matrix positions = blend_exemplars(model.exemplars, strength);
  // Below strength 0 (the neutral class's mean) the poses are the blend's and the timing the
  // tempo's from 0: the data's weaker classes may play shorter than the neutral one (an
  // exhausted wave does), against a strength response the data's way; above the strongest
  // exemplar the tempo goes on from it.
  const double top = model.exemplars.takes.back().strength;
  if (strength < 0.0 || strength > top)
    positions = played_faster(positions, rate_to_tempo(model, positions, strength, strength < 0.0 ? 0.0 : top));
  restore_bone_lengths(positions, model.skeleton, model.bone_lengths, model.rigid);
  // A blend of two unlike poses can bring a joint near its parent, and the restored bone
  // then whips round: where a joint outruns the fastest training joint, the whole motion
  // plays slower by as much (the takes' own timing elsewhere).
  const double peak = peak_joint_speed(model, positions);
  if (model.max_joint_speed > 0 && peak > model.max_joint_speed) {
    positions = played_faster(positions, model.max_joint_speed / peak);
    restore_bone_lengths(positions, model.skeleton, model.bone_lengths, model.rigid);
  }
  if (model.floor) keep_feet_above_floor(positions, find_legs(model.skeleton), model.floor->height);
  Motion m;
  m.skeleton = model.skeleton;
  m.frame_rate = model.frame_rate;
  m.metres_per_unit = model.metres_per_unit;
  m.positions = positions / model.metres_per_unit;
  if (model.floor) plant_walking_feet(m, model.root_joint, model.floor->height, model.max_joint_speed);
  return m;
}

}  // namespace emotune::motion
