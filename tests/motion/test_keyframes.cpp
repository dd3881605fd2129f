#include <gtest/gtest.h>

#include <cmath>
#include <numeric>

#include "emotune/motion/cubic_spline.h"
#include "emotune/motion/dynamic_time_warping.h"
#include "emotune/motion/keyframe_registration.h"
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
  EXPECT_THROW(CubicSpline(Eigen::VectorXd::Zero(2), Eigen::MatrixXd::Zero(2, 1)), emotune::InvalidArgument);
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
  EXPECT_THROW(select_keyframes(m.positions.topRows(1), 13), emotune::InvalidArgument);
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
  // A damaged model's keyframes can end at any time: refused, not sampled.
  DecodedKeyframes endless = decoded;
  endless.times[12] = 3.3e36;
  EXPECT_THROW(frames_from_keyframes(endless, m.frame_rate), emotune::InvalidArgument);
  endless.times[12] = std::nan("");
  EXPECT_THROW(frames_from_keyframes(endless, m.frame_rate), emotune::InvalidArgument);
  const Vector stats = motion_statistics(m.positions, m.frame_rate, root);
  EXPECT_EQ(stats.size(), 7 * m.joint_count());
  EXPECT_GT(stats[root], 0.9);  // the hips travel at about 1.4 m/s
}

TEST(Features, MotionVectorRoundTripWithoutPca) {
  Matrix f = Matrix::Random(13, 12);
  const Vector v = motion_vector(f, nullptr);
  EXPECT_EQ(v.size(), 13 * 12);
  EXPECT_LT((keyframe_features_from_vector(v, 13, nullptr) - f).cwiseAbs().maxCoeff(), 1e-15);
  EXPECT_THROW(keyframe_features_from_vector(v.head(100), 13, nullptr), emotune::InvalidArgument);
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
  EXPECT_THROW(dtw_mean_joint_error(m.positions, Matrix(0, m.positions.cols())), emotune::InvalidArgument);
}

TEST(DynamicTimeWarping, PathMatchesEachFrameToItsRepeats) {
  const Motion m = normalized(motion_from_bvh(emotune::test::synthetic_walk(1, 2, 40)));
  Matrix slow(2 * m.frame_count(), m.positions.cols());
  for (int f = 0; f < m.frame_count(); ++f) slow.row(2 * f) = slow.row(2 * f + 1) = m.positions.row(f);
  const auto path = dtw_path(m.positions, slow);
  EXPECT_EQ(path.front(), std::make_pair(0, 0));
  EXPECT_EQ(path.back(), std::make_pair(m.frame_count() - 1, 2 * m.frame_count() - 1));
  for (std::size_t k = 1; k < path.size(); ++k) {
    EXPECT_GE(path[k].first, path[k - 1].first);
    EXPECT_GE(path[k].second, path[k - 1].second);
    EXPECT_LE(path[k].first + path[k].second - path[k - 1].first - path[k - 1].second, 2);  // one step
  }
  for (const auto& [a, b] : path) EXPECT_EQ(a, b / 2);  // zero cost only on a frame's own repeats
  EXPECT_THROW(dtw_path(m.positions, Matrix(0, m.positions.cols())), emotune::InvalidArgument);
}

// A take played with a non-uniform time warp: its registered keyframes are the frames
// showing the reference's keyframe poses, and curve simplification over one take alone
// is select_keyframes.
TEST(KeyframeRegistration, FindsTheSamePhaseInATimeWarpedTake) {
  const Motion m = normalized(motion_from_bvh(emotune::test::synthetic_walk(1, 3, 90)));
  const int root = moving_root(m), n = m.frame_count(), warped_frames = 120;
  std::vector<int> source(warped_frames);  // warped frame -> the reference frame it shows
  Matrix warped(warped_frames, m.positions.cols());
  for (int f = 0; f < warped_frames; ++f) {
    const double t = static_cast<double>(f) / (warped_frames - 1);
    source[f] = static_cast<int>(std::lround((n - 1) * t * t));  // slow first, fast at the end
    warped.row(f) = m.positions.row(source[f]);
  }
  const Matrix reference_poses = root_relative_poses(m.positions, root);
  const Matrix poses = root_relative_poses(warped, root);
  const std::vector<int> matched = matched_frames(reference_poses, poses);
  ASSERT_EQ(matched.size(), static_cast<std::size_t>(n));
  std::vector<int> identity(n);
  std::iota(identity.begin(), identity.end(), 0);
  const std::vector<int> reference_keys = select_common_keyframes({&m.positions}, {identity}, 13);
  EXPECT_EQ(reference_keys, select_keyframes(m.positions, 13));
  const std::vector<int> keys = registered_keyframes(matched, reference_keys, warped_frames);
  ASSERT_EQ(keys.size(), 13u);
  EXPECT_EQ(keys.front(), 0);
  EXPECT_EQ(keys.back(), warped_frames - 1);
  for (std::size_t k = 0; k < keys.size(); ++k) {
    if (k > 0) {
      EXPECT_GT(keys[k], keys[k - 1]);
    }
    EXPECT_NEAR(source[keys[k]], reference_keys[k], 3) << k;  // the same phase, up to the warp's rounding
  }
  EXPECT_THROW(registered_keyframes(matched, reference_keys, 12), emotune::InvalidArgument);

  // The medoid of three copies shifted by 0, 5 and 10 cm is the middle one.
  Matrix up = reference_poses, further = reference_poses;
  up.array() += 0.05;
  further.array() += 0.1;
  EXPECT_EQ(medoid_by_dtw({further, up, reference_poses}), 1);
  EXPECT_THROW(medoid_by_dtw({}), emotune::InvalidArgument);
}
