#include <gtest/gtest.h>

#include <limits>

#include "emotune/motion/floor_contact.h"

using namespace emotune::motion;

namespace {
// Hips -> UpperLeg -> LowerLeg -> Foot -> Toes (the Bandai-Namco names), one leg.
Skeleton leg_skeleton() {
  Skeleton s;
  const char* names[] = {"Hips", "UpperLeg_L", "LowerLeg_L", "Foot_L", "Toes_L"};
  for (int j = 0; j < 5; ++j) {
    Joint joint;
    joint.name = names[j];
    joint.parent = j - 1;
    s.joints.push_back(joint);
  }
  return s;
}

// Frame 0: the leg bent, foot above the floor at 0. Frame 1: straight, the toe 5 cm
// below it. Frame 2: bent, the ankle 2 cm below it. Metres.
Matrix leg_frames() {
  Matrix p(3, 15);
  p.row(0) << 0, 1.0, 0, 0.1, 0.95, 0, 0.1, 0.55, 0.1, 0.1, 0.12, 0, 0.1, 0.05, 0.12;
  p.row(1) << 0, 0.92, 0, 0.1, 0.87, 0, 0.1, 0.47, 0, 0.1, 0.07, 0, 0.1, -0.05, 0.1;
  p.row(2) << 0, 0.85, 0, 0.1, 0.80, 0, 0.1, 0.42, 0.12, 0.1, -0.02, 0, 0.1, 0.02, 0.12;
  return p;
}

double distance(const Matrix& p, int f, int a, int b) { return (p.block<1, 3>(f, 3 * a) - p.block<1, 3>(f, 3 * b)).norm(); }
}  // namespace

TEST(FloorContact, FindsTheLegByItsToe) {
  const std::vector<Leg> legs = find_legs(leg_skeleton());
  ASSERT_EQ(legs.size(), 1u);
  EXPECT_EQ(legs[0].hip, 1);
  EXPECT_EQ(legs[0].knee, 2);
  EXPECT_EQ(legs[0].ankle, 3);
  EXPECT_EQ(legs[0].toe, 4);
  Skeleton no_toes = leg_skeleton();
  no_toes.joints[4].name = "Heel_L";
  EXPECT_TRUE(find_legs(no_toes).empty());
  EXPECT_NEAR(lowest_foot_height(leg_frames(), legs), -0.05, 1e-12);
}

TEST(FloorContact, RaisesFeetOntoTheFloorKeepingTheBones) {
  const std::vector<Leg> legs = find_legs(leg_skeleton());
  const Matrix before = leg_frames();
  Matrix after = before;
  keep_feet_above_floor(after, legs, 0.0);
  EXPECT_EQ(after.row(0), before.row(0));  // above the floor: untouched
  for (int f = 1; f < 3; ++f) {
    EXPECT_NEAR(std::min(after(f, 3 * 3 + 1), after(f, 3 * 4 + 1)), 0.0, 1e-12) << f;  // on the floor, not above it
    EXPECT_EQ(after.row(f).head(6), before.row(f).head(6));  // the hips and the hip joint stay
    for (int j = 2; j < 5; ++j) EXPECT_NEAR(distance(after, f, j, j - 1), distance(before, f, j, j - 1), 1e-12) << f;
    // The foot is lifted straight up, not turned.
    EXPECT_LT(((after.block<1, 3>(f, 12) - after.block<1, 3>(f, 9)) - (before.block<1, 3>(f, 12) - before.block<1, 3>(f, 9)))
                  .norm(),
              1e-12);
  }
  // The straight leg bends its knee forward, towards the toe (+z); the bent one keeps its side.
  EXPECT_GT(after(1, 3 * 2 + 2), 0.01);
  EXPECT_GT(after(2, 3 * 2 + 2), before(2, 3 * 2 + 2));
  // No floor, no change.
  Matrix unchanged = before;
  keep_feet_above_floor(unchanged, legs, -std::numeric_limits<double>::infinity());
  EXPECT_EQ(unchanged, before);
}
