#include <gtest/gtest.h>

#include <random>

#include <Eigen/Geometry>

#include "emotune/motion/bvh.h"
#include "emotune/motion/kinematics.h"
#include "emotune/motion/motion.h"
#include "synthetic_motion.h"
#include "../test_support.h"

using namespace emotune::motion;
using emotune::test::fixture;

TEST(Kinematics, RotationTurnsTheChild) {
  // Root at (1, 2, 3), rotated 90 degrees about Z: the child offset (10, 0, 0) points along +Y.
  const BvhFile bvh = parse_bvh(
      "HIERARCHY\nROOT a\n{\nOFFSET 0 0 0\nCHANNELS 6 Xposition Yposition Zposition Zrotation Xrotation Yrotation\n"
      "JOINT b\n{\nOFFSET 10 0 0\nCHANNELS 3 Zrotation Xrotation Yrotation\n}\n}\nMOTION\nFrames: 1\n"
      "Frame Time: 0.1\n1 2 3 90 0 0 0 0 0\n",
      "chain.bvh");
  const Eigen::MatrixXd p = forward_kinematics(bvh.skeleton, bvh.channels);
  EXPECT_NEAR(p(0, 0), 1, 1e-12);
  EXPECT_NEAR(p(0, 3), 1, 1e-9);
  EXPECT_NEAR(p(0, 4), 12, 1e-9);
  EXPECT_NEAR(p(0, 5), 3, 1e-9);
}

TEST(Kinematics, PositionChannelsReplaceTheOffset) {
  const BvhFile bvh = parse_bvh(
      "HIERARCHY\nROOT a\n{\nOFFSET 0 0 0\nCHANNELS 3 Xposition Yposition Zposition\n"
      "JOINT b\n{\nOFFSET 0 90 0\nCHANNELS 3 Xposition Yposition Zposition\n}\n}\nMOTION\nFrames: 1\n"
      "Frame Time: 0.1\n0 0 0 5 80 -400\n",
      "hips.bvh");
  const Eigen::MatrixXd p = forward_kinematics(bvh.skeleton, bvh.channels);
  EXPECT_NEAR(p(0, 4), 80, 1e-12);
  EXPECT_NEAR(p(0, 5), -400, 1e-12);
}

TEST(Kinematics, EulerAnglesRecoverEveryAxisOrder) {
  std::mt19937 random(3);
  std::uniform_real_distribution<double> angle(-3.0, 3.0);
  const int orders[6][3] = {{0, 1, 2}, {0, 2, 1}, {1, 0, 2}, {1, 2, 0}, {2, 0, 1}, {2, 1, 0}};
  for (const auto& o : orders) {
    for (int trial = 0; trial < 50; ++trial) {
      const Eigen::Matrix3d R = (Eigen::AngleAxisd(angle(random), Eigen::Vector3d::Unit(o[0])) *
                                 Eigen::AngleAxisd(angle(random), Eigen::Vector3d::Unit(o[1])) *
                                 Eigen::AngleAxisd(angle(random), Eigen::Vector3d::Unit(o[2])))
                                    .toRotationMatrix();
      const Eigen::Vector3d e = euler_angles(R, o[0], o[1], o[2]);
      const Eigen::Matrix3d back = (Eigen::AngleAxisd(e[0], Eigen::Vector3d::Unit(o[0])) *
                                    Eigen::AngleAxisd(e[1], Eigen::Vector3d::Unit(o[1])) *
                                    Eigen::AngleAxisd(e[2], Eigen::Vector3d::Unit(o[2])))
                                       .toRotationMatrix();
      EXPECT_LT((back - R).norm(), 1e-9);
      EXPECT_LE(e.cwiseAbs().maxCoeff(), M_PI + 1e-9);
    }
  }
}

TEST(Kinematics, SolvedRotationsReproduceRotationOnlySkeleton) {
  // Every joint below the root has rotation channels only, in different orders, so the
  // positions come back only if the rotations were solved right.
  BvhFile bvh = read_bvh(fixture("motion/mixed_orders.bvh").string());
  const Eigen::MatrixXd positions = forward_kinematics(bvh.skeleton, bvh.channels);
  const Eigen::MatrixXd channels = solve_channels(bvh.skeleton, positions);
  const Eigen::MatrixXd again = forward_kinematics(bvh.skeleton, channels);
  EXPECT_LT((again - positions).cwiseAbs().maxCoeff(), 1e-8);
}

TEST(Kinematics, SolvedRotationsReproduceSyntheticWalk) {
  const BvhFile bvh = emotune::test::synthetic_walk(2, 7);
  const Eigen::MatrixXd positions = forward_kinematics(bvh.skeleton, bvh.channels);
  const Eigen::MatrixXd again = forward_kinematics(bvh.skeleton, solve_channels(bvh.skeleton, positions));
  EXPECT_LT((again - positions).cwiseAbs().maxCoeff(), 1e-8);
}

TEST(Kinematics, AnglesStayContinuous) {
  // A joint spinning steadily past 180 degrees must not jump by 360 between frames.
  BvhFile bvh = parse_bvh(
      "HIERARCHY\nROOT a\n{\nOFFSET 0 0 0\nCHANNELS 3 Zrotation Xrotation Yrotation\n"
      "JOINT b\n{\nOFFSET 10 0 0\nCHANNELS 3 Zrotation Xrotation Yrotation\n}\n}\nMOTION\nFrames: 1\n"
      "Frame Time: 0.1\n0 0 0 0 0 0\n",
      "spin.bvh");
  bvh.channels = Eigen::MatrixXd::Zero(40, 6);
  for (int f = 0; f < 40; ++f) bvh.channels(f, 0) = 10.0 * f;
  const Eigen::MatrixXd p = forward_kinematics(bvh.skeleton, bvh.channels);
  const Eigen::MatrixXd c = solve_channels(bvh.skeleton, p);
  for (int f = 1; f < 40; ++f) EXPECT_LT(std::abs(c(f, 0) - c(f - 1, 0)), 20.0) << "frame " << f;
}

TEST(Kinematics, SaveMotionWritesBvhThatReadsBack) {
  const Motion m = load_motion(fixture("motion/walk_cut.bvh").string());
  const auto path = (std::filesystem::temp_directory_path() / "emotune_kinematics_rt.bvh").string();
  save_motion(path, m);
  const Motion again = load_motion(path);
  EXPECT_LT((again.positions - m.positions).cwiseAbs().maxCoeff(), 1e-4);
  EXPECT_DOUBLE_EQ(again.frame_rate, 30.0);
  std::filesystem::remove(path);
}
