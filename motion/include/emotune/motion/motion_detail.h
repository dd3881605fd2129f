#pragma once
// MotionDetail: what the keyframes drop, given back from a training take (detail
// transfer). 13 keyframes cannot hold a wave's ~12 hand cycles, and a blend of takes whose
// cycles are out of phase averages the rest away; dynamic time warping, though, aligns
// phase, so a motion that really waves comes closer to an unseen wave than a blurred hold.
// A donor is one training take's residual: its root-relative positions minus the
// decoder's own reconstruction through its keyframes at its keyframe times (about zero at
// the keyframes, continuous), kept per keyframe segment. Synthesis adds the donor nearest
// in strength, each donor segment resampled to the synthesized segment's duration (a
// faster tempo waves faster). Donors are not blended: out-of-phase residuals cancel. So a
// slider crossing the midpoint between two donors' strengths switches the detail: the
// cycles jump to another take's (donors of one class have about the same strength, so in
// practice that happens midway between two classes' strengths).
//
// Thread safety: MotionDetail is a value; nearest() is const and safe from many threads;
// the free functions touch only their arguments (`positions` in place).
#include <vector>

#include "emotune/core/errors.h"
#include "emotune/motion/motion.h"

namespace emotune::motion {

struct DetailDonor {
  double strength = 0.0;  // the take's strength in its model's units
  Vector key_times;       // its q keyframe times (s), the first 0
  Matrix residual;        // frames x 3J, metres, at the model's frame rate; root x, z are 0
  // This donor's amplitude factor (times MotionDetail::gain): calibrated in training so that
  // synthesis at the donor's strength moves the hands as fast as the donor's take did (a
  // residual added to another take's spline loses some of its speed); 1 in files before
  // version 7.
  double gain = 1.0;
};

struct MotionDetail {
  std::vector<DetailDonor> donors;  // increasing strength; none = no detail
  double gain = 0.0;                // amplitude factor on the residual; 0 = no detail

  bool empty() const { return donors.empty() || gain == 0.0; }
  // The donor whose strength is nearest `strength` (the weaker one on ties); nullptr
  // when empty().
  const DetailDonor* nearest(double strength) const;
};

// The donor of a take: `positions` (frames x 3J, metres, normalized) minus
// `reconstruction` (the same shape: the decoder's frames through `keyframes`), both taken
// relative to their root's horizontal position (the root's path stays the keyframes':
// where a take drifts is not detail), rounded to whole millimetres (what a model file
// keeps). Joints above the moving root get no residual. `keyframes`: increasing frame
// indices, the first 0 and the last frames - 1.
DetailDonor detail_donor(const Matrix& positions, const Matrix& reconstruction, const std::vector<int>& keyframes,
                         const Skeleton& skeleton, double frame_rate, int root, double strength);

// Adds gain x the donor's residual to `positions` (frames at `frame_rate` from time 0,
// keyframes at `key_times`, q of them as the donor has): a frame at fraction u of
// segment k gets the donor's residual at fraction u of its own segment k (linear between
// its frames), times segment_gain[k] when given (q values). Where the synthesized segment
// is more than twice shorter than the donor's, the residual's amplitude shrinks by as
// much (it would flick the limbs). Throws InvalidArgument when the keyframe counts differ,
// there are fewer than 2 keyframes or segment_gain does not have q values.
void add_detail(Matrix& positions, const Vector& key_times, double frame_rate, const DetailDonor& donor, double gain,
                const Vector* segment_gain = nullptr);

// Every rigid bone (parents first) put back at `lengths[j]` along its current direction
// from its parent, the joints below moving with it.
void restore_bone_lengths(Matrix& positions, const Skeleton& skeleton, const Vector& lengths,
                          const std::vector<bool>& rigid);

}  // namespace emotune::motion
