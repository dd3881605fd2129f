#include "emotune/motion/motion_detail.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "emotune/motion/keyframe_registration.h"

namespace emotune::motion {

namespace {
// How much faster than in its donor the detail may play (donor segment / synthesized
// segment duration) before its amplitude is cut by as much.
constexpr double kMaxSqueeze = 2.0;
}  // namespace

const DetailDonor* MotionDetail::nearest(double strength) const {
  if (empty()) return nullptr;
  const DetailDonor* best = &donors.front();
  for (const DetailDonor& d : donors)
    if (std::abs(d.strength - strength) < std::abs(best->strength - strength)) best = &d;
  return best;
}

DetailDonor detail_donor(const Matrix& positions, const Matrix& reconstruction, const std::vector<int>& keyframes,
                         const Skeleton& skeleton, double frame_rate, int root, double strength) {
  DetailDonor donor;
  donor.strength = strength;
  donor.key_times.resize(static_cast<Eigen::Index>(keyframes.size()));
  for (std::size_t k = 0; k < keyframes.size(); ++k) donor.key_times[k] = keyframes[k] / frame_rate;
  const Matrix residual = root_relative_poses(positions, root) - root_relative_poses(reconstruction, root);
  donor.residual = (residual * 1000.0).array().round() / 1000.0;
  for (int a = skeleton.joints[root].parent; a >= 0; a = skeleton.joints[a].parent)
    donor.residual.middleCols<3>(3 * a).setZero();
  return donor;
}

void add_detail(Matrix& positions, const Vector& key_times, double frame_rate, const DetailDonor& donor, double gain,
                const Vector* segment_gain) {
  const Eigen::Index q = key_times.size(), last = donor.residual.rows() - 1;
  if (q != donor.key_times.size() || q < 2 || (segment_gain && segment_gain->size() != q))
    throw InvalidArgument("add_detail: " + std::to_string(q) + " keyframes against the donor's " +
                                std::to_string(donor.key_times.size()));
  Eigen::Index k = 1;
  for (Eigen::Index f = 0; f < positions.rows(); ++f) {
    const double t = f / frame_rate;
    while (k + 1 < q && key_times[k] < t) ++k;
    const double span = key_times[k] - key_times[k - 1];
    const double u = span > 0 ? std::clamp((t - key_times[k - 1]) / span, 0.0, 1.0) : 1.0;
    const double frame =
        std::clamp((donor.key_times[k - 1] + u * (donor.key_times[k] - donor.key_times[k - 1])) * frame_rate, 0.0,
                   static_cast<double>(last));
    const Eigen::Index a = static_cast<Eigen::Index>(frame), b = std::min(a + 1, last);
    const double w = frame - a;
    // A donor segment squeezed into a much shorter one would flick the limbs: its amplitude
    // shrinks instead (the residual is about 0 at the keyframes, so this stays continuous).
    const double squeeze = span > 0 ? (donor.key_times[k] - donor.key_times[k - 1]) / span : 1.0;
    const double amplitude =
        (squeeze > kMaxSqueeze ? kMaxSqueeze / squeeze : 1.0) * (segment_gain ? (*segment_gain)[k] : 1.0);
    positions.row(f) += gain * amplitude * ((1 - w) * donor.residual.row(a) + w * donor.residual.row(b));
  }
}

void restore_bone_lengths(Matrix& positions, const Skeleton& skeleton, const Vector& lengths,
                          const std::vector<bool>& rigid) {
  // In place, parents first (joints[j].parent < j): every joint first becomes its bone,
  // children before parents, then a position again below its restored parent.
  for (int j = skeleton.joint_count() - 1; j >= 0; --j) {
    const int p = skeleton.joints[j].parent;
    if (p < 0) continue;
    auto bone = positions.middleCols<3>(3 * j);
    bone -= positions.middleCols<3>(3 * p);
    // Where a rigid bone has no direction (or the joint is not rigid) it moves with its parent.
    if (!rigid[j]) continue;
    const Matrix d = bone;  // a plain matrix: Eigen rounds a strided block's norms otherwise
    const Eigen::ArrayXd n = d.rowwise().norm().array();
    bone = (d.array().colwise() * (n > 1e-12).select(lengths[j] / n, 1.0)).matrix();
  }
  for (int j = 0; j < skeleton.joint_count(); ++j) {
    const int p = skeleton.joints[j].parent;
    if (p >= 0) positions.middleCols<3>(3 * j) += positions.middleCols<3>(3 * p);
  }
}

}  // namespace emotune::motion
