#include <gtest/gtest.h>

#include <cstdio>
#include <filesystem>

#include "emotune/motion/bvh.h"
#include "emotune/motion/motion.h"
#include "emotune/motion/motion_error.h"
#include "../test_support.h"

using namespace emotune::motion;
using emotune::test::fixture;

TEST(Bvh, ReadsBandaiCut) {
  const BvhFile bvh = read_bvh(fixture("motion/walk_cut.bvh").string());
  EXPECT_EQ(bvh.skeleton.joint_count(), 22);
  EXPECT_EQ(bvh.skeleton.channel_count(), 132);
  EXPECT_EQ(bvh.channels.rows(), 21);
  EXPECT_NEAR(bvh.frame_time, 1.0 / 30.0, 1e-6);
  EXPECT_EQ(bvh.skeleton.joints[1].name, "Hips");
  EXPECT_EQ(bvh.skeleton.joints[1].parent, 0);
  EXPECT_EQ(bvh.skeleton.joints[5].end_sites.size(), 1u);  // Head
  EXPECT_EQ(bvh.skeleton.joints[0].channels[3], Channel::Zrotation);
}

TEST(Bvh, ReadsMixedRotationOrdersTabsAndCrlf) {
  const BvhFile bvh = read_bvh(fixture("motion/mixed_orders.bvh").string());
  ASSERT_EQ(bvh.skeleton.joint_count(), 7);
  EXPECT_EQ(bvh.skeleton.channel_count(), 24);
  EXPECT_EQ(bvh.skeleton.joints[2].channels[0], Channel::Zrotation);
  EXPECT_EQ(bvh.skeleton.joints[3].channels[0], Channel::Yrotation);
  EXPECT_EQ(bvh.skeleton.joints[4].end_sites.size(), 1u);
  EXPECT_EQ(bvh.channels.rows(), 3);
}

TEST(Bvh, FormatParseRoundTripIsExactToTenDigits) {
  const BvhFile bvh = read_bvh(fixture("motion/walk_cut.bvh").string());
  const BvhFile again = parse_bvh(format_bvh(bvh), "memory");
  EXPECT_TRUE(same_hierarchy(bvh.skeleton, again.skeleton));
  EXPECT_LT((bvh.channels - again.channels).cwiseAbs().maxCoeff(), 1e-6);
}

struct BrokenCase {
  const char* file;
  int line;          // expected line (0: any)
  const char* text;  // expected part of the message
};

class BrokenBvh : public ::testing::TestWithParam<BrokenCase> {};

TEST_P(BrokenBvh, IsRefusedWithFileLineAndProblem) {
  const BrokenCase c = GetParam();
  const std::string path = fixture(std::string("motion/") + c.file).string();
  try {
    read_bvh(path);
    FAIL() << c.file << " was accepted";
  } catch (const MotionFormatError& e) {
    EXPECT_EQ(e.file(), path);
    if (c.line > 0) {
      EXPECT_EQ(e.line(), c.line) << e.what();
    }
    EXPECT_NE(std::string(e.what()).find(c.text), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find(path), std::string::npos);
  }
}

INSTANTIATE_TEST_SUITE_P(
    Fixtures, BrokenBvh,
    ::testing::Values(BrokenCase{"truncated.bvh", 0, "truncated"},
                      BrokenCase{"wrong_value_count.bvh", 139, "has 131 values, the hierarchy declares 132"},
                      BrokenCase{"nan_value.bvh", 137, "'nan' is not a finite number"},
                      BrokenCase{"non_numeric.bvh", 138, "'1.2.3x' is not a finite number"},
                      BrokenCase{"zero_frames.bvh", 133, "zero frames"},
                      BrokenCase{"unknown_rotation.bvh", 13, "unknown channel or rotation order 'Wrotation'"},
                      BrokenCase{"duplicate_joint.bvh", 0, "duplicate joint name 'Shoulder_L'"},
                      BrokenCase{"wrong_channel_count.bvh", 0, "joint 'Spine'"},
                      BrokenCase{"does_not_exist.bvh", 0, "no such file"}));

TEST(Bvh, RefusesUnbalancedAndEmptyText) {
  EXPECT_THROW(parse_bvh("", "empty.bvh"), MotionFormatError);
  EXPECT_THROW(parse_bvh("HIERARCHY\nROOT a\n{\nOFFSET 0 0 0\nCHANNELS 1 Xposition\n", "open.bvh"), MotionFormatError);
  EXPECT_THROW(parse_bvh("HIERARCHY\nROOT a\n{\nOFFSET 0 0 0\nCHANNELS 1 Xposition\n}\nMOTION\nFrames: 2\n"
                         "Frame Time: 0.1\n1\n2\n3\n4\n",
                         "extra.bvh"),
               MotionFormatError);
  EXPECT_NO_THROW(parse_bvh("HIERARCHY\nROOT a\n{\nOFFSET 0 0 0\nCHANNELS 1 Xposition\n}\nMOTION\nFrames: 2\n"
                            "Frame Time: 0.1\n1\n2\n",
                            "ok.bvh"));
}

TEST(Bvh, WriteIsAtomicAndLeavesNoTemporary) {
  const auto dir = std::filesystem::temp_directory_path() / "emotune_bvh_write";
  std::filesystem::create_directories(dir);
  const auto path = (dir / "out.bvh").string();
  const BvhFile bvh = read_bvh(fixture("motion/mixed_orders.bvh").string());
  write_bvh(path, bvh);
  int files = 0;
  for (const auto& e : std::filesystem::directory_iterator(dir)) files += e.is_regular_file();
  EXPECT_EQ(files, 1);
  EXPECT_EQ(read_bvh(path).channels.rows(), 3);
  EXPECT_THROW(write_bvh((dir / "missing" / "x.bvh").string(), bvh), std::runtime_error);
  std::filesystem::remove_all(dir);
}
