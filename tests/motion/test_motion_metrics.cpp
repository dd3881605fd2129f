// Motion metrics on synthetic motions whose speeds and cycles are known in closed form.
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "emotune/motion/motion_evaluation.h"
#include "emotune/motion/motion_metrics.h"
#include "synthetic_motion.h"

using namespace emotune::motion;

namespace {
// 60 Hz, `seconds` long, in centimetres (metres_per_unit 0.01, to check the scaling): the
// hips travel along +z at 0.1 mm/s (so they are the moving root), the feet with them, the
// head turns on a circle of radius 5 cm once a second, each hand swings along x as
// 10 cm x sin(2 pi f t) about the hips, plus `jitter` metres of noise.
Motion waving(double seconds, double f, double jitter = 0.0) {
  Motion m;
  m.skeleton = emotune::test::synthetic_skeleton();
  m.frame_rate = 60.0;
  m.metres_per_unit = 0.01;
  const int frames = static_cast<int>(std::lround(seconds * m.frame_rate)) + 1;
  const int J = m.skeleton.joint_count();
  m.positions = Matrix::Zero(frames, 3 * J);
  std::mt19937_64 random(7);
  std::normal_distribution<double> noise(0.0, jitter);
  for (int f0 = 0; f0 < frames; ++f0) {
    const double t = f0 / m.frame_rate;
    for (int j = 0; j < J; ++j) m.positions.block<1, 3>(f0, 3 * j) << j * 10.0, 100.0, 0.01 * t;
    const int head = 2, hands[2] = {4, 6};
    m.positions(f0, 3 * head) += 5.0 * std::cos(2 * M_PI * t);
    m.positions(f0, 3 * head + 1) += 5.0 * std::sin(2 * M_PI * t);
    for (int h : hands) {
      m.positions(f0, 3 * h) += 10.0 * std::sin(2 * M_PI * f * t) + (jitter > 0 ? 100.0 * noise(random) : 0.0);
    }
  }
  return m;
}
}  // namespace

TEST(MotionMetrics, JointGroupsByName) {
  const Skeleton s = emotune::test::synthetic_skeleton();
  const JointGroups g = joint_groups(s, 0);
  EXPECT_EQ(g.hands, (std::vector<int>{4, 6}));
  EXPECT_EQ(g.feet, (std::vector<int>{8, 10}));
  EXPECT_EQ(g.head, (std::vector<int>{2}));
  EXPECT_EQ(g.root, (std::vector<int>{0}));
}

TEST(MotionMetrics, SpeedsDurationAndCyclesOfAKnownWave) {
  // 1 Hz for 3 s: the samples hit every peak, so the hand travels 4 x 10 cm per second.
  const MotionMetrics m = motion_metrics(waving(3.0, 1.0));
  EXPECT_NEAR(m.duration, 3.0, 1e-12);
  EXPECT_NEAR(m.group_speed(JointGroup::Hands), 0.4, 1e-4);
  EXPECT_NEAR(m.group_speed(JointGroup::Root), 1e-4, 1e-9);
  EXPECT_NEAR(m.group_speed(JointGroup::Feet), 1e-4, 1e-9);
  // A chord of the circle per frame: 2 r sin(pi / 60) x 60.
  EXPECT_NEAR(m.group_speed(JointGroup::Head), 2 * 0.05 * std::sin(M_PI / 60) * 60, 1e-6);
  EXPECT_DOUBLE_EQ(m.hand_cycles, 3.0);
}

TEST(MotionMetrics, HandCyclesFollowTheFrequencyAndIgnoreJitter) {
  EXPECT_DOUBLE_EQ(motion_metrics(waving(4.0, 2.0)).hand_cycles, 8.0);
  EXPECT_DOUBLE_EQ(motion_metrics(waving(6.0, 0.5)).hand_cycles, 3.0);
  // Half a millimetre of noise on a 10 cm swing adds no cycle.
  EXPECT_DOUBLE_EQ(motion_metrics(waving(4.0, 2.0, 0.0005)).hand_cycles, 8.0);
}

TEST(MotionMetrics, HysteresisCountsOnlyFullSwings) {
  Vector v(9);
  v << 1, 0.1, -0.1, 0.1, -1, -0.1, 0.1, -0.1, 1;  // small wiggles about zero are not crossings
  EXPECT_EQ(hysteresis_zero_crossings(v), 2);
  EXPECT_EQ(hysteresis_zero_crossings(Vector::Zero(5)), 0);
}

TEST(MotionMetrics, MeanLeavesMissingValuesOut) {
  MotionMetrics a = motion_metrics(waving(3.0, 1.0)), b = a;
  b.hand_cycles = NAN;
  b.duration = 5.0;
  const MotionMetrics mean = mean_metrics({a, b});
  EXPECT_DOUBLE_EQ(mean.hand_cycles, 3.0);
  EXPECT_DOUBLE_EQ(mean.duration, 4.0);
}

TEST(Expressiveness, GoalIsFifteenPercentEitherWay) {
  ExpressivenessAt at;
  at.class_mean.duration = 2.0;
  at.synthesized.duration = 2.0 * 1.14;
  EXPECT_TRUE(at.within_goal(4));
  at.synthesized.duration = 2.0 * 0.84;
  EXPECT_FALSE(at.within_goal(4));
  EXPECT_NEAR(at.ratio(4), 0.84, 1e-12);
  // A group neither motion has (NaN in both) does not count against the goal.
  EXPECT_TRUE(at.within_goal(0));
  at.synthesized.speed[0] = 1.0;
  EXPECT_FALSE(at.within_goal(0));
}
