#pragma once
// The decoder: a model's motion vector -> frames on its source skeleton, in named stages
// (docs/motion.md "The pipeline", step 6-8):
//   1. time_keyframes: keyframe poses and velocities from the vector, segment durations by
//      Eq. 2 (least squares over joints, root-relative, no segment faster on average than
//      2/3 of the fastest training joint);
//   2. rescale_to_tempo: time uniformly rescaled to the tempo, when one is given;
//   3. frames_within_speed: the spline through the keyframes (frames_on_skeleton), a
//      segment that moves a joint faster than the fastest training joint slowed by as
//      much, up to kMaxSpeedPasses;
//   4. add_detail: a donor's detail at the model's gain, bones restored, its amplitude cut
//      per segment where it would outrun the training speed (the timing stays);
//   5. the feet kept above the floor (with a floor);
//   6. with a registered pose vector: those root-relative poses, decoded likewise to the
//      same duration with the detail, on this vector's root path;
//   7. a walk's feet planted (plant_walking_feet), when asked and with a floor.
// Thread safety: functions of their arguments (the model is read only); safe from many
// threads at once.
#include <vector>

#include "emotune/motion/motion_features.h"
#include "emotune/motion/motion_model.h"

namespace emotune::motion {

struct DecodeOptions {
  // The tempo in the model's tempo.target units; 0 or less: Eq. 2's timing as is.
  double tempo = 0.0;
  // A registered motion vector (for registered_poses): the root-relative poses are that
  // vector's, decoded to the same duration with the detail, the root's (x, z) path the
  // decoded vector's, resampled to their frames. Null: the vector's own poses.
  const Vector* pose_vector = nullptr;
  // Detail added at model.detail.gain (add_detail); none when null.
  const DetailDonor* donor = nullptr;
  // Plant a walk's feet at the end (with a floor). The tempo is fitted on decodes without
  // it: the timing is the keyframes', the feet are placed after.
  bool plant_feet = true;
};

// Frames at the model's rate, source units, as described above. requires: motion_vector
// (and *pose_vector) of the model's regressor's (pose regressor's) output size.
Motion decode(const MotionModel& model, const Vector& motion_vector, const DecodeOptions& options = {});

// The synthesis of a model with exemplars at `strength` (any finite strength): their
// blend (blend_exemplars); below strength 0 (the neutral class's mean) and above the
// strongest exemplar its timing rescaled uniformly to the tempo's ratio to the motion at 0
// or at that exemplar (tempo_at; none without a tempo); bones restored to the model's
// lengths; where a joint then outruns the fastest training joint the whole motion slowed
// by as much; the feet kept above the floor and a walk's feet planted (with a floor).
// Frames in source units. requires: !model.exemplars.empty().
Motion decode_exemplars(const MotionModel& model, double strength);

// Keyframe poses -> frames (metres). Rigid bones are splined as rotations from their mean
// direction and rebuilt with `lengths` down the hierarchy; other joints as positions;
// joints above `root` stay at their first-frame position; a joint on a bone of no length
// stays on its parent. Shared with the detail layer's residuals (the decoder's own spline).
Matrix frames_on_skeleton(const Skeleton& skeleton, const Vector& lengths, const std::vector<bool>& rigid, int root,
                          const DecodedKeyframes& keys, double frame_rate);

// A motion's mean joint or wrist speed (m/s, positions in metres) or duration (s): what
// a tempo of `target` sets.
double timing(const Motion& metres, TempoTarget target);

}  // namespace emotune::motion
