#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

#include "emotune/motion/motion.h"
#include "emotune/motion/motion_csv.h"
#include "emotune/motion/motion_dataset.h"
#include "emotune/motion/motion_error.h"
#include "emotune/motion/normalization.h"
#include "emotune/motion/ptd.h"
#include "synthetic_motion.h"
#include "../test_support.h"

using namespace emotune::motion;
using emotune::test::fixture;

TEST(Ptd, ReadsPointsYUpInInches) {
  const Motion m = read_ptd(fixture("motion/tiny.ptd").string());
  ASSERT_EQ(m.joint_count(), 15);
  EXPECT_EQ(m.frame_count(), 10);
  EXPECT_DOUBLE_EQ(m.frame_rate, 60.0);
  EXPECT_DOUBLE_EQ(m.metres_per_unit, 0.0254);
  EXPECT_EQ(m.skeleton.joints[0].name, "Pelvis");
  const int head = m.skeleton.find("Head"), ankle = m.skeleton.find("LAnkle");
  ASSERT_GE(head, 0);
  EXPECT_GT(m.position(0, head).y(), m.position(0, ankle).y() + 30);  // Z up became Y up
  for (int j = 1; j < m.joint_count(); ++j) EXPECT_LT(m.skeleton.joints[j].parent, j);
}

TEST(Ptd, RefusesTruncatedAndBadFiles) {
  try {
    read_ptd(fixture("motion/truncated.ptd").string());
    FAIL();
  } catch (const MotionFormatError& e) {
    EXPECT_NE(std::string(e.what()).find("5 of 10 frames"), std::string::npos) << e.what();
  }
  const auto path = (std::filesystem::temp_directory_path() / "emotune_bad.ptd").string();
  std::ofstream(path) << "2\n1 2 3\n";
  try {
    read_ptd(path);
    FAIL();
  } catch (const MotionFormatError& e) {
    EXPECT_EQ(e.line(), 2);
    EXPECT_NE(std::string(e.what()).find("expected 45"), std::string::npos);
  }
  std::ofstream(path) << "zero\n";
  EXPECT_THROW(read_ptd(path), MotionFormatError);
  std::filesystem::remove(path);
}

TEST(MotionIo, LoadMotionDispatchesAndGuessesUnits) {
  const Motion bvh = load_motion(fixture("motion/walk_cut.bvh").string());
  EXPECT_DOUBLE_EQ(bvh.metres_per_unit, 0.01);
  EXPECT_EQ(bvh.frame_count(), 21);
  EXPECT_THROW(load_motion("motion.fbx"), std::runtime_error);
  EXPECT_THROW(load_motion(fixture("motion/nan_value.bvh").string()), MotionFormatError);
}

TEST(MotionIo, CsvHasHeaderAndOneRowPerFrame) {
  const Motion m = load_motion(fixture("motion/walk_cut.bvh").string());
  const std::string csv = format_csv(m);
  EXPECT_EQ(csv.rfind("frame,time,joint_Root_x,joint_Root_y,joint_Root_z,Hips_x", 0), 0u);
  EXPECT_EQ(std::count(csv.begin(), csv.end(), '\n'), 22);
}

TEST(MotionIo, BoneLengthsRigidBonesAndMovingRoot) {
  const Motion m = load_motion(fixture("motion/walk_cut.bvh").string());
  EXPECT_EQ(moving_root(m), 1);  // joint_Root stays at the origin, the hips move
  const auto rigid = rigid_bones(m);
  EXPECT_FALSE(rigid[0]);
  EXPECT_FALSE(rigid[1]);
  EXPECT_TRUE(rigid[m.skeleton.find("LowerArm_L")]);
  EXPECT_NEAR(median_bone_lengths(m)[m.skeleton.find("LowerArm_L")], 24.3286, 1e-3);
  EXPECT_EQ(joint_speeds(m).rows(), 20);
}

TEST(Normalization, RemovesStartPositionAndHeading) {
  const emotune::motion::BvhFile bvh = emotune::test::synthetic_walk(1, 3);
  Motion m = motion_from_bvh(bvh);
  // Turn the whole motion by 70 degrees about Y and move it: normalized stays the same.
  Motion turned = m;
  const double a = 70.0 * M_PI / 180.0;
  for (int f = 0; f < m.frame_count(); ++f)
    for (int j = 0; j < m.joint_count(); ++j) {
      const double x = m.positions(f, 3 * j), z = m.positions(f, 3 * j + 2);
      turned.positions(f, 3 * j) = std::cos(a) * x + std::sin(a) * z + 500;
      turned.positions(f, 3 * j + 2) = -std::sin(a) * x + std::cos(a) * z - 300;
    }
  const Motion n1 = normalized(m), n2 = normalized(turned);
  EXPECT_DOUBLE_EQ(n1.metres_per_unit, 1.0);
  EXPECT_LT((n1.positions - n2.positions).cwiseAbs().maxCoeff(), 1e-9);
  EXPECT_NEAR(n1.position(0, 0).x(), 0.0, 1e-12);
  EXPECT_NEAR(n1.position(0, 0).z(), 0.0, 1e-12);
  EXPECT_NEAR(n1.position(0, 0).y(), 0.9, 0.05);  // metres
  // It walks forward, along +Z.
  const Eigen::Vector3d end = n1.position(n1.frame_count() - 1, 0);
  EXPECT_GT(end.z(), 0.5);
  EXPECT_LT(std::abs(end.x()), 0.1 * end.z());
  EXPECT_NEAR(n1.skeleton.joints[1].offset.y(), 0.30, 1e-12);  // offsets scaled too
}

TEST(Normalization, FindsLeftRightPairs) {
  const auto pairs = left_right_pairs(emotune::test::synthetic_skeleton());
  ASSERT_FALSE(pairs.empty());
  const auto s = emotune::test::synthetic_skeleton();
  EXPECT_EQ(s.joints[pairs[0].first].name, "UpperLeg_L");  // nearest the root
  Motion ptd = read_ptd(fixture("motion/tiny.ptd").string());
  const auto p = left_right_pairs(ptd.skeleton);
  ASSERT_FALSE(p.empty());
  EXPECT_EQ(ptd.skeleton.joints[p[0].first].name, "LHip");
}

TEST(Dataset, ParsesTakeNames) {
  auto a = parse_take_name("/x/dataset-2_wave-both-hands_active_013.bvh");
  ASSERT_TRUE(a);
  EXPECT_EQ(a->action, "wave-both-hands");
  EXPECT_EQ(a->style, "active");
  auto b = parse_take_name("ale_walk_an_1_fin.ptd");
  ASSERT_TRUE(b);
  EXPECT_EQ(b->style, "angry");
  EXPECT_FALSE(parse_take_name("walk.bvh"));
  EXPECT_FALSE(parse_take_name("ale_walk_xx_1_fin.ptd"));
}

TEST(Dataset, LoadTakesReportsBadFilesAndMismatchedSkeletons) {
  const auto dir = std::filesystem::temp_directory_path() / "emotune_takes";
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  write_bvh((dir / "dataset-9_walk_normal_001.bvh").string(), emotune::test::synthetic_walk(1, 1));
  write_bvh((dir / "dataset-9_walk_active_001.bvh").string(), emotune::test::synthetic_walk(2, 2));
  std::filesystem::copy_file(fixture("motion/walk_cut.bvh"), dir / "dataset-9_walk_sad_001.bvh");  // other skeleton
  std::filesystem::copy_file(fixture("motion/nan_value.bvh"), dir / "dataset-9_walk_happy_001.bvh");
  std::filesystem::copy_file(fixture("motion/mixed_orders.bvh"), dir / "unlabelled.bvh");
  std::vector<LoadFailure> failures;
  const auto takes = load_takes({dir.string()}, 2, &failures);
  EXPECT_EQ(takes.size(), 2u);
  ASSERT_EQ(failures.size(), 3u);
  std::string all;
  for (const auto& f : failures) all += f.path + ": " + f.message + "\n";
  EXPECT_NE(all.find("skeleton differs from the training set's: joint 1 is 'joint_Root'"), std::string::npos) << all;
  EXPECT_NE(all.find("not a finite number"), std::string::npos) << all;
  EXPECT_NE(all.find("file name follows neither"), std::string::npos) << all;
  EXPECT_EQ(takes[0].rotation_statistics.size(), 2 * 3 * 11);
  std::filesystem::remove_all(dir);
}
