#include <gtest/gtest.h>

#include "emotune/motion/cubic_spline.h"
#include "emotune/motion/dynamic_time_warping.h"
#include "emotune/motion/keyframes.h"
#include "emotune/motion/motion.h"
#include "emotune/motion/motion_features.h"
#include "emotune/motion/normalization.h"
#include "synthetic_motion.h"

using namespace emotune::motion;

TEST(CubicSpline, InterpolatesKnotsAndLines) {
  Eigen::VectorXd t(4);
  t << 0, 1, 3, 4;
  Eigen::MatrixXd y(4, 2);
  y << 0, 1, 2, 3, 6, 7, 8, 9;  // column 0 = 2 t, column 1 = 2 t + 1: a line
  const CubicSpline spline(t, y);
  const Eigen::MatrixXd at_knots = spline.evaluate(t);
  EXPECT_LT((at_knots - y).cwiseAbs().maxCoeff(), 1e-12);
  Eigen::VectorXd q(3);
  q << 0.5, 2.0, 3.7;
  const Eigen::MatrixXd v = spline.evaluate(q);
  for (int i = 0; i < 3; ++i) EXPECT_NEAR(v(i, 0), 2 * q[i], 1e-12);
  EXPECT_THROW(CubicSpline(Eigen::VectorXd::Zero(2), Eigen::MatrixXd::Zero(2, 1)), std::invalid_argument);
}

TEST(Keyframes, KeepEndsCountAndErrorFallsWithMoreKeys) {
  const Motion m = normalized(motion_from_bvh(emotune::test::synthetic_walk(1, 5, 90)));
  const auto keys = select_keyframes(m.positions, 13);
  ASSERT_EQ(keys.size(), 13u);
  EXPECT_EQ(keys.front(), 0);
  EXPECT_EQ(keys.back(), 89);
  EXPECT_TRUE(std::is_sorted(keys.begin(), keys.end()));
  const double e5 = mean_joint_error(m.positions, reconstruct_from_keyframes(m.positions, select_keyframes(m.positions, 5)));
  const double e13 = mean_joint_error(m.positions, reconstruct_from_keyframes(m.positions, keys));
  EXPECT_LT(e13, e5);
  EXPECT_LT(e13, 0.03);  // a few cm: 13 keys for five arm swings
  EXPECT_EQ(select_keyframes(m.positions.topRows(4), 13).size(), 4u);
  EXPECT_THROW(select_keyframes(m.positions.topRows(1), 13), std::invalid_argument);
}

TEST(Features, DecodeRecoversKeyframeTimesAndPoses) {
  const Motion m = normalized(motion_from_bvh(emotune::test::synthetic_walk(2, 9, 75)));
  const int root = moving_root(m);
  const auto keys = select_keyframes(m.positions, 13);
  const Matrix features = keyframe_features(m.positions, keys, m.frame_rate, root);
  ASSERT_EQ(features.rows(), 13);
  ASSERT_EQ(features.cols(), 6 * m.joint_count());
  EXPECT_NEAR(features(3, 3 * root), 0.0, 1e-12);  // poses are relative to the root's x, z
  const DecodedKeyframes decoded = decode_keyframes(features, 1.0 / m.frame_rate, root);
  for (int k = 0; k < 13; ++k) {
    EXPECT_NEAR(decoded.times[k], keys[k] / m.frame_rate, 1e-9) << k;
    EXPECT_LT((decoded.poses.row(k) - m.positions.row(keys[k])).cwiseAbs().maxCoeff(), 1e-9) << k;
  }
  const Matrix frames = frames_from_keyframes(decoded, m.frame_rate);
  EXPECT_EQ(frames.rows(), m.frame_count());
  EXPECT_LT(mean_joint_error(frames, m.positions), 0.06);
  const Vector stats = motion_statistics(m.positions, m.frame_rate, root);
  EXPECT_EQ(stats.size(), 7 * m.joint_count());
  EXPECT_GT(stats[root], 0.9);  // the hips travel at about 1.4 m/s
}

TEST(Features, MotionVectorRoundTripWithoutPca) {
  Matrix f = Matrix::Random(13, 12);
  const Vector v = motion_vector(f, nullptr);
  EXPECT_EQ(v.size(), 13 * 12);
  EXPECT_LT((keyframe_features_from_vector(v, 13, nullptr) - f).cwiseAbs().maxCoeff(), 1e-15);
  EXPECT_THROW(keyframe_features_from_vector(v.head(100), 13, nullptr), std::invalid_argument);
}

TEST(DynamicTimeWarping, IgnoresTimingButNotShape) {
  const Motion m = normalized(motion_from_bvh(emotune::test::synthetic_walk(1, 2, 60)));
  EXPECT_NEAR(dtw_mean_joint_error(m.positions, m.positions), 0.0, 1e-12);
  // Every frame shown twice: same path, half speed.
  Matrix slow(2 * m.frame_count(), m.positions.cols());
  for (int f = 0; f < m.frame_count(); ++f) slow.row(2 * f) = slow.row(2 * f + 1) = m.positions.row(f);
  EXPECT_NEAR(dtw_mean_joint_error(m.positions, slow), 0.0, 1e-12);
  Matrix moved = m.positions;
  moved.array() += 0.1;
  EXPECT_GT(dtw_mean_joint_error(m.positions, moved), 0.1);
  EXPECT_THROW(dtw_mean_joint_error(m.positions, Matrix(0, m.positions.cols())), std::invalid_argument);
}
