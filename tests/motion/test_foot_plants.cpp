// The footskate cleanup (foot_plants.h): a walker whose feet glide with its hips gets
// planted feet, its hips, bones and knees kept; the shipped energy walk plants its toes.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>

#include "emotune/motion/motion_model_io.h"
#include "emotune/motion/floor_contact.h"
#include "emotune/motion/foot_plants.h"
#include "emotune/motion/motion_model.h"
#include "emotune/motion/normalization.h"
#include "../test_support.h"

using namespace emotune::motion;

namespace {
constexpr double kPi = 3.14159265358979323846;

// Hips -> UpperLeg -> LowerLeg -> Foot -> Toes, both legs (the Bandai-Namco names).
Skeleton biped() {
  Skeleton s;
  const char* names[] = {"Hips", "UpperLeg_L", "LowerLeg_L", "Foot_L", "Toes_L",
                         "UpperLeg_R", "LowerLeg_R", "Foot_R", "Toes_R"};
  const int parents[] = {-1, 0, 1, 2, 3, 0, 5, 6, 7};
  for (int j = 0; j < 9; ++j) {
    Joint joint;
    joint.name = names[j];
    joint.parent = parents[j];
    s.joints.push_back(joint);
  }
  return s;
}

// Metres, 30 Hz, 4 s: hips travelling +Z at 1.2 m/s; each leg swings +-12 degrees about
// the hip at 1 stride/s, half a stride apart, the knee bent 10-30 degrees, so its foot
// moves back relative to the hips at most at ~0.6 m/s and glides forward in the world.
Motion gliding_walker() {
  Motion m;
  m.skeleton = biped();
  m.frame_rate = 30.0;
  m.metres_per_unit = 1.0;
  const int frames = 120;
  m.positions = Matrix::Zero(frames, 27);
  const double thigh = 0.5, shin = 0.5;
  const Eigen::Vector3d foot(0, -0.05, 0.14);
  for (int f = 0; f < frames; ++f) {
    const double t = f / m.frame_rate;
    const Eigen::Vector3d hips(0, 0.92, 0.9 * t);
    m.positions.block<1, 3>(f, 0) = hips.transpose();
    for (int side = 0; side < 2; ++side) {
      const double phase = 2 * kPi * t + side * kPi;
      const double swing = 12 * kPi / 180 * std::sin(phase), bend = (30 + 10 * std::cos(phase)) * kPi / 180;
      const Eigen::Vector3d hip = hips + Eigen::Vector3d(side ? -0.1 : 0.1, -0.05, 0);
      const Eigen::Vector3d knee = hip + thigh * Eigen::Vector3d(0, -std::cos(swing + bend / 2), std::sin(swing + bend / 2));
      const Eigen::Vector3d ankle =
          knee + shin * Eigen::Vector3d(0, -std::cos(swing - bend / 2), std::sin(swing - bend / 2));
      const int first = 1 + 4 * side;
      m.positions.block<1, 3>(f, 3 * first) = hip.transpose();
      m.positions.block<1, 3>(f, 3 * (first + 1)) = knee.transpose();
      m.positions.block<1, 3>(f, 3 * (first + 2)) = ankle.transpose();
      m.positions.block<1, 3>(f, 3 * (first + 3)) = (ankle + foot).transpose();
    }
  }
  return m;
}

// Percent of the toes' frames within 1 cm of `floor` and slower than 0.1 m/s (metres).
double planted_share(const Motion& metres, double floor) {
  int planted = 0, frames = 0;
  for (const Leg& leg : find_legs(metres.skeleton))
    for (int f = 0; f + 1 < metres.frame_count(); ++f, ++frames) {
      const double speed = (metres.position(f + 1, leg.toe) - metres.position(f, leg.toe)).norm() * metres.frame_rate;
      if (metres.position(f, leg.toe).y() < floor + 0.01 && speed < 0.1) ++planted;
    }
  return 100.0 * planted / frames;
}
}  // namespace

TEST(FootPlants, FindsAlternatingStancesInAWalk) {
  const Motion walker = gliding_walker();
  const auto stances = find_stances(walker.positions, find_legs(walker.skeleton), 0, walker.frame_rate);
  ASSERT_EQ(stances.size(), 2u);
  for (const auto& own : stances) {
    EXPECT_GE(own.size(), 3u);  // 4 strides, the first and last maybe cut
    for (std::size_t k = 0; k + 1 < own.size(); ++k) EXPECT_LT(own[k].last, own[k + 1].first);
  }
  // The left foot stands while it moves back relative to the hips: sin falls from its
  // maximum (t = 0.25 s) to its minimum (0.75 s), centred at 0.5 s = frame 15.
  bool found = false;
  for (const Stance& s : stances[0]) found |= s.first <= 15 && s.last >= 15;
  EXPECT_TRUE(found);
  // Standing still is no walk.
  Motion still = walker;
  for (int f = 0; f < still.frame_count(); ++f) still.positions.row(f) = walker.positions.row(0);
  for (const auto& own : find_stances(still.positions, find_legs(still.skeleton), 0, still.frame_rate))
    EXPECT_TRUE(own.empty());
}

TEST(FootPlants, PlantsAGlidingFootKeepingHipsAndBones) {
  const Motion before = gliding_walker();
  const std::vector<Leg> legs = find_legs(before.skeleton);
  const double floor = lowest_foot_height(before.positions, legs);
  ASSERT_LT(planted_share(before, floor), 5.0);
  Motion after = before;
  plant_walking_feet(after, 0, floor, 6.0);
  ASSERT_TRUE(after.positions.allFinite());
  EXPECT_GT(planted_share(after, floor), 30.0);
  const Matrix lengths_before = bone_lengths(before), lengths_after = bone_lengths(after);
  EXPECT_LT((lengths_after - lengths_before).cwiseAbs().maxCoeff(), 1e-9);
  EXPECT_LE(joint_speeds(after).maxCoeff(), 6.0 + 1e-9);
  for (const Leg& leg : legs)
    for (int f = 0; f < after.frame_count(); ++f) {
      EXPECT_EQ(after.position(f, leg.hip), before.position(f, leg.hip));  // hips stay
      EXPECT_GE(after.position(f, leg.toe).y(), floor - 1e-9);
      EXPECT_GE(after.position(f, leg.ankle).y(), floor - 1e-9);
      // The knee still bends forward: in front of the line from hip to ankle.
      const Eigen::Vector3d hip = after.position(f, leg.hip), axis = (after.position(f, leg.ankle) - hip).normalized();
      const Eigen::Vector3d knee = after.position(f, leg.knee) - hip, forward = Eigen::Vector3d::UnitZ();
      EXPECT_GT((knee - knee.dot(axis) * axis).dot(forward - forward.dot(axis) * axis), 0.0) << f;
    }
  EXPECT_EQ(after.positions.leftCols(3), before.positions.leftCols(3));
}

TEST(FootPlants, LeavesAStandingMotionAlone) {
  Motion still = gliding_walker();
  for (int f = 0; f < still.frame_count(); ++f) still.positions.row(f) = gliding_walker().positions.row(0);
  const Matrix before = still.positions;
  plant_walking_feet(still, 0, 0.0, 6.0);
  EXPECT_EQ(still.positions, before);
}

// The shipped energy walk: main (before the cleanup) planted its toes in 4-9 % of the
// frames over -0.5..1.5, the takes 23-48 %.
TEST(FootPlants, TheShippedEnergyWalkPlantsItsToes) {
  const auto file = emotune::test::shipped("motion/energy_walk.yml");
  const MotionModel model = load_motion_model(file.string());
  for (double strength : {-0.5, 0.0, 0.5, 1.0, 1.5}) {
    const Motion metres = rescaled(model.synthesize(strength), 1.0);
    EXPECT_GE(planted_share(metres, model.floor->height), 15.0) << strength;
    EXPECT_LE(joint_speeds(metres).maxCoeff(), 1.2 * model.max_joint_speed) << strength;
  }
}
