#include "emotune/motion/motion_model.h"

#include <algorithm>
#include <cmath>
#include <sstream>
#include <stdexcept>

#include "emotune/motion/keyframes.h"
#include "emotune/motion/motion_decoder.h"
#include "emotune/motion/motion_features.h"

namespace emotune::motion {

const char* ranker_input_name(RankerInput input) {
  switch (input) {
    case RankerInput::MotionVector: return "motion vector";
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

Vector ranker_input_row(RankerInput input, const Vector& motion_vector, const Motion& m, int root) {
  if (input == RankerInput::MotionVector) return motion_vector;
  return motion_statistics(m.positions, m.frame_rate, root);
}

Vector MotionModel::ranker_features(const Motion& normalized) const {
  Vector vector;
  if (ranker_input == RankerInput::MotionVector) {
    const auto keys = select_keyframes(normalized.positions, keyframes);
    if (static_cast<int>(keys.size()) != keyframes)
      throw InvalidArgument("motion too short: " + std::to_string(normalized.frame_count()) + " frames, needs " +
                            std::to_string(keyframes));
    vector = motion_vector(keyframe_features(normalized.positions, keys, normalized.frame_rate, root_joint),
                           use_pca ? &pca : nullptr);
  }
  return ranker_input_row(ranker_input, vector, normalized, root_joint);
}

double MotionModel::strength(const Motion& normalized) const {
  return (ranker.score(ranker_features(normalized)) - neutral_score) / (strongest_score - neutral_score);
}

Vector MotionModel::motion_vector_at(double s) const {
  if (!(s >= kMinStrength && s <= kMaxStrength)) {
    std::ostringstream msg;
    msg << "strength " << s << " is outside [" << kMinStrength << ", " << kMaxStrength
        << "] (0 = neutral, 1 = the mean of the strongest class, '" << emotion << "')";
    throw std::out_of_range(msg.str());
  }
  return regressor.predict(std::clamp(s, min_training_strength, max_training_strength));
}

Vector MotionModel::pose_vector_at(double s) const {
  if (!registered_poses) return {};
  return registered_poses->regressor.predict(std::clamp(s, min_training_strength, max_training_strength));
}

const char* keyframes_name(const MotionModel& model) {
  return model.registered_poses ? "registered poses"
         : model.keyframe_source == KeyframeSource::Registered ? "registered"
                                                                : "per take";
}

std::string MotionModel::beyond_training_note(double strength) const {
  // With exemplars the poses are held beyond the outermost ones.
  const double low = exemplars.empty() ? min_training_strength : exemplars.takes.front().strength;
  const double high = exemplars.empty() ? max_training_strength : exemplars.takes.back().strength;
  const double nearest = std::clamp(strength, low, high);
  if (nearest == strength) return {};
  std::ostringstream note;
  note.setf(std::ios::fixed);
  note.precision(2);
  note << "beyond the " << (exemplars.empty() ? "training" : "exemplars'") << " strengths " << low << ".." << high
       << ": ";
  // A held tempo stops at the training strengths, which lie beyond the exemplars'.
  const double timing = tempo.held() ? std::clamp(strength, min_training_strength, max_training_strength) : strength;
  if (timing == nearest)
    note << "the motion is the one at " << nearest;
  else
    note << "the poses are those at " << nearest << ", the timing " << timing << "'s";
  return note.str();
}

double MotionModel::tempo_at(double s) const {
  if (tempo.held()) s = std::clamp(s, min_training_strength, max_training_strength);
  return tempo.line.output_dimension() == 1 ? std::exp(tempo.line.predict(s)[0]) : 0.0;
}

Motion MotionModel::synthesize(double s) const {
  motion_vector_at(s);  // the range check
  return synthesize_unchecked(s);
}

Motion MotionModel::synthesize_unchecked(double s) const {
  if (!exemplars.empty()) return decode_exemplars(*this, s);
  DecodeOptions options;
  options.tempo = tempo_at(s);
  const Vector poses = pose_vector_at(s);
  if (registered_poses) options.pose_vector = &poses;
  options.donor = detail.nearest(s);
  return decode(*this, regressor.predict(std::clamp(s, min_training_strength, max_training_strength)), options);
}

}  // namespace emotune::motion
