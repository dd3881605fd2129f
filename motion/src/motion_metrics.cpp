#include "emotune/motion/motion_metrics.h"

#include <algorithm>
#include <cctype>
#include <cmath>

namespace emotune::motion {

namespace {
std::string lower(std::string s) {
  std::transform(s.begin(), s.end(), s.begin(), [](unsigned char c) { return std::tolower(c); });
  return s;
}

bool named(const std::string& lowered, std::initializer_list<const char*> words) {
  for (const char* w : words)
    if (lowered.find(w) != std::string::npos) return true;
  return false;
}

// The joints named like one of `words` with no such joint above them (a chain's first).
std::vector<int> first_named(const Skeleton& skeleton, std::initializer_list<const char*> words) {
  std::vector<int> out;
  std::vector<bool> inside(skeleton.joint_count(), false);
  for (int j = 0; j < skeleton.joint_count(); ++j) {
    const int p = skeleton.joints[j].parent;
    const bool below = p >= 0 && inside[p];
    const bool match = named(lower(skeleton.joints[j].name), words);
    inside[j] = below || match;
    if (match && !below) out.push_back(j);
  }
  return out;
}

double mean_speed(const Matrix& speeds, const std::vector<int>& joints) {
  if (joints.empty() || speeds.rows() == 0) return NAN;
  double sum = 0.0;
  for (int j : joints) sum += speeds.col(j).mean();
  return sum / static_cast<double>(joints.size());
}
}  // namespace

const char* joint_group_name(JointGroup group) {
  switch (group) {
    case JointGroup::Hands: return "hands";
    case JointGroup::Feet: return "feet";
    case JointGroup::Head: return "head";
    case JointGroup::Root: return "root";
  }
  return "";
}

std::vector<int> wrist_joints(const Skeleton& skeleton) { return first_named(skeleton, {"hand", "wrist"}); }

int body_root(const Skeleton& skeleton, int fallback) {
  std::vector<int> limbs = wrist_joints(skeleton);
  for (int j : first_named(skeleton, {"foot", "ankle", "toe"})) limbs.push_back(j);
  if (limbs.size() < 2) return fallback;
  // The deepest joint above all of them: the chain from the first limb up, cut where a
  // later limb's chain leaves it.
  std::vector<int> chain;
  for (int a = limbs[0]; a >= 0; a = skeleton.joints[a].parent) chain.insert(chain.begin(), a);
  std::size_t depth = chain.size();
  for (std::size_t l = 1; l < limbs.size(); ++l) {
    std::vector<int> other;
    for (int a = limbs[l]; a >= 0; a = skeleton.joints[a].parent) other.insert(other.begin(), a);
    std::size_t common = 0;
    while (common < std::min(depth, other.size()) && chain[common] == other[common]) ++common;
    depth = common;
  }
  return depth > 0 ? chain[depth - 1] : fallback;
}

JointGroups joint_groups(const Skeleton& skeleton, int fallback_root) {
  JointGroups g;
  g.hands = wrist_joints(skeleton);
  g.feet = first_named(skeleton, {"foot", "ankle"});
  if (g.feet.empty()) g.feet = first_named(skeleton, {"toe"});
  g.head = first_named(skeleton, {"head"});
  if (g.head.size() > 1) g.head.resize(1);
  g.root = {body_root(skeleton, fallback_root)};
  return g;
}

const std::vector<int>& members(const JointGroups& groups, JointGroup group) {
  switch (group) {
    case JointGroup::Hands: return groups.hands;
    case JointGroup::Feet: return groups.feet;
    case JointGroup::Head: return groups.head;
    case JointGroup::Root: break;
  }
  return groups.root;
}

double mean_wrist_speed(const Motion& metres) {
  const double speed = mean_speed(joint_speeds(metres), wrist_joints(metres.skeleton));
  return std::isnan(speed) ? 0.0 : speed;
}

int hysteresis_zero_crossings(const Vector& signal, double hysteresis) {
  if (signal.size() == 0) return 0;
  const double h = hysteresis * std::sqrt(signal.squaredNorm() / static_cast<double>(signal.size()));
  if (!(h > 0)) return 0;
  int crossings = 0, side = 0;
  for (Eigen::Index i = 0; i < signal.size(); ++i) {
    const int now = signal[i] > h ? 1 : signal[i] < -h ? -1 : 0;
    if (now == 0) continue;
    if (side != 0 && now != side) ++crossings;
    side = now;
  }
  return crossings;
}

MotionMetrics motion_metrics(const Motion& motion) {
  MotionMetrics out;
  out.duration = motion.duration();
  Motion metres = motion;
  metres.positions *= motion.metres_per_unit;
  const JointGroups groups = joint_groups(metres.skeleton, moving_root(metres));
  const int root = groups.root.front();
  const Matrix speeds = joint_speeds(metres);
  for (JointGroup g : kJointGroups) out.speed[static_cast<int>(g)] = mean_speed(speeds, members(groups, g));
  const Eigen::Index n = metres.positions.rows();
  if (groups.hands.empty() || n < 3) return out;
  double cycles = 0.0;
  for (int hand : groups.hands) {
    Matrix velocity(n - 1, 3);
    for (Eigen::Index f = 0; f + 1 < n; ++f)
      velocity.row(f) = (metres.positions.block<1, 3>(f + 1, 3 * hand) - metres.positions.block<1, 3>(f + 1, 3 * root)) -
                        (metres.positions.block<1, 3>(f, 3 * hand) - metres.positions.block<1, 3>(f, 3 * root));
    const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> solver(velocity.transpose() * velocity);
    const Vector along = velocity * solver.eigenvectors().col(2);  // the largest eigenvalue's
    cycles += 0.5 * hysteresis_zero_crossings(along);
  }
  out.hand_cycles = cycles / static_cast<double>(groups.hands.size());
  return out;
}

const char* expressiveness_quantity_name(int quantity) {
  if (quantity < 4) return joint_group_name(kJointGroups[quantity]);
  return quantity == 4 ? "duration" : "hand cycles";
}

double expressiveness_quantity(const MotionMetrics& m, int quantity) {
  if (quantity < 4) return m.speed[quantity];
  return quantity == 4 ? m.duration : m.hand_cycles;
}

MotionMetrics mean_metrics(const std::vector<MotionMetrics>& metrics) {
  MotionMetrics out;
  double sum[kExpressivenessQuantities] = {};
  int count[kExpressivenessQuantities] = {};
  for (const MotionMetrics& m : metrics)
    for (int q = 0; q < kExpressivenessQuantities; ++q) {
      const double v = expressiveness_quantity(m, q);
      if (!std::isnan(v)) sum[q] += v, ++count[q];
    }
  for (int q = 0; q < 4; ++q) out.speed[q] = count[q] ? sum[q] / count[q] : NAN;
  out.duration = count[4] ? sum[4] / count[4] : 0.0;
  out.hand_cycles = count[5] ? sum[5] / count[5] : NAN;
  return out;
}

}  // namespace emotune::motion
