// The detail layer (motion_detail.h): donors' residuals per keyframe segment, resampled to
// the synthesized segments, bones restored; a model whose takes shake their hands faster
// than 13 keyframes can hold gets that shake back; version-5 files load without detail.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <iterator>

#include "emotune/motion/motion_model_io.h"
#include "emotune/motion/keyframe_registration.h"
#include "emotune/motion/motion_detail.h"
#include "emotune/motion/motion_metrics.h"
#include "emotune/motion/motion_model.h"
#include "emotune/motion/motion_training.h"
#include "synthetic_motion.h"

using namespace emotune::motion;

namespace {

// A skeleton of a root and one bone (for the free functions).
Skeleton two_joints() {
  Skeleton s;
  Joint root, tip;
  root.name = "Root";
  tip.name = "Tip";
  tip.parent = 0;
  tip.offset = {0, 1, 0};
  s.joints = {root, tip};
  return s;
}

// Synthetic walks held in place whose left arm also shakes at 5 Hz (6 frames a cycle at 30 Hz: far
// more cycles than 13 keyframes hold), the shake growing with the level.
std::vector<Take> shaking_takes() {
  static const char* styles[] = {"exhausted", "normal", "active"};
  std::vector<Take> takes;
  for (int level = 0; level < 3; ++level)
    for (int i = 0; i < 8; ++i) {
      auto bvh = emotune::test::synthetic_walk(level, 100 * level + i, 75 + 5 * i);
      for (Eigen::Index f = 0; f < bvh.channels.rows(); ++f) {
        bvh.channels(f, 0) = 30, bvh.channels(f, 2) = 40;  // in place, as a wave
        // UpperArm_L's X rotation (the shoulder)
        bvh.channels(f, 13) += (20.0 + 10.0 * level) * std::sin(2 * M_PI * 5.0 * f * bvh.frame_time + i);
      }
      takes.push_back(make_take("shake" + std::to_string(level) + "_" + std::to_string(i), {"shake", styles[level]},
                                motion_from_bvh(bvh), rotation_channel_statistics(bvh.skeleton, bvh.channels)));
    }
  return takes;
}

double mean_speed(const Motion& m, int joint) { return joint_speeds(m).col(joint).mean(); }

}  // namespace

TEST(MotionDetail, DonorIsTheTakeLessItsReconstructionRelativeToTheRoot) {
  const Skeleton s = two_joints();
  Matrix positions(3, 6), reconstruction(3, 6);
  positions << 0, 0, 0, 0, 1, 0,  //
      1, 0, 0, 1.5, 1, 0,         //
      2, 0, 0, 2, 1, 0;
  reconstruction << 0, 0, 0, 0, 1, 0,  //
      0.5, 0, 0, 0.5, 1, 0,            //
      2, 0, 0, 2, 1, 0;
  const DetailDonor d = detail_donor(positions, reconstruction, {0, 2}, s, 10.0, 0, 0.3);
  EXPECT_DOUBLE_EQ(d.strength, 0.3);
  ASSERT_EQ(d.key_times.size(), 2);
  EXPECT_DOUBLE_EQ(d.key_times[1], 0.2);
  // The root's x differs (its path is the keyframes'): no residual there; the tip is 0.5 m
  // further out from the root in the take's middle frame.
  EXPECT_DOUBLE_EQ(d.residual(1, 0), 0.0);
  EXPECT_NEAR(d.residual(1, 3), 0.5, 1e-12);
  EXPECT_NEAR(d.residual.row(0).cwiseAbs().maxCoeff(), 0.0, 1e-12);
}

TEST(MotionDetail, AddsEachDonorSegmentOverTheSynthesizedSegment) {
  DetailDonor donor;
  donor.key_times = Vector::LinSpaced(3, 0.0, 0.4);  // keyframes at frames 0, 2, 4 (10 Hz)
  donor.residual = Matrix::Zero(5, 6);
  donor.residual.col(3) << 0, 1, 0, -1, 0;
  Vector key_times(3);
  key_times << 0.0, 0.2, 0.4;  // the same: the residual as it is
  Matrix same = Matrix::Zero(5, 6);
  add_detail(same, key_times, 10.0, donor, 0.5);
  EXPECT_NEAR((same.col(3) - 0.5 * donor.residual.col(3)).cwiseAbs().maxCoeff(), 0.0, 1e-12);
  // The first segment twice as long: its swing takes twice the frames; the second as it is.
  key_times << 0.0, 0.4, 0.6;
  Matrix longer = Matrix::Zero(7, 6);
  add_detail(longer, key_times, 10.0, donor, 1.0);
  Vector expected(7);
  expected << 0, 0.5, 1, 0.5, 0, -1, 0;
  EXPECT_NEAR((longer.col(3) - expected).cwiseAbs().maxCoeff(), 0.0, 1e-12);
  // Four times shorter than in the donor: the amplitude is cut so that the swing plays at
  // most twice as fast.
  donor.key_times << 0.0, 0.8, 1.6;
  donor.residual = Matrix::Zero(17, 6);
  donor.residual(8, 3) = 0.0;
  for (int f = 0; f <= 8; ++f) donor.residual(f, 3) = std::sin(M_PI * f / 8.0);
  key_times << 0.0, 0.2, 0.4;
  Matrix shorter = Matrix::Zero(5, 6);
  add_detail(shorter, key_times, 10.0, donor, 1.0);
  EXPECT_NEAR(shorter(1, 3), 0.5, 1e-12);  // the donor's peak, at half its amplitude
  EXPECT_THROW(add_detail(shorter, Vector::Zero(4), 10.0, donor, 1.0), emotune::InvalidArgument);
}

TEST(MotionDetail, NearestDonorAndBonesRestored) {
  MotionDetail detail;
  EXPECT_EQ(detail.nearest(0.0), nullptr);
  for (double s : {0.0, 0.5, 1.0}) detail.donors.push_back(DetailDonor{s, {}, {}});
  EXPECT_EQ(detail.nearest(0.7), nullptr) << "gain 0 is no detail";
  detail.gain = 1.0;
  EXPECT_DOUBLE_EQ(detail.nearest(0.7)->strength, 0.5);
  EXPECT_DOUBLE_EQ(detail.nearest(0.25)->strength, 0.0);  // ties: the weaker
  EXPECT_DOUBLE_EQ(detail.nearest(3.0)->strength, 1.0);

  Matrix positions(1, 6);
  positions << 1, 2, 3, 1, 2, 5;  // the tip 2 m above... along z
  restore_bone_lengths(positions, two_joints(), Vector::Ones(2), {false, true});
  EXPECT_NEAR((positions.row(0).tail(3) - Eigen::RowVector3d(1, 2, 4)).norm(), 0.0, 1e-12);
}

// A wave in miniature: the shake is too fast for 13 keyframes, a blend of takes
// averages what is left of it away, and the detail gives it back; the cross-validation
// keeps it, the bones and the speed limit hold, and the model file keeps it (version 8),
// where a version-5 file has none.
TEST(MotionDetail, RestoresAShakeTheKeyframesDrop) {
  const std::vector<Take> takes = shaking_takes();
  MotionModelTrainer keyframes;  // the detail is the keyframe synthesis'
  keyframes.synthesis = MotionModelTrainer::Synthesis::Keyframes;
  const TrainingResult result = train_motion_models(takes, keyframes);
  ASSERT_EQ(result.models.size(), 1u);
  const MotionModel& model = result.models[0];
  ASSERT_GT(model.detail.gain, 0.0) << "the cross-validation did not keep the detail";
  EXPECT_EQ(model.detail.donors.size(), 9u);
  const int hand = model.skeleton.find("Hand_L");
  double take_speed = 0.0;  // the normal takes' mean hand speed (cm/s as the synthesis)
  int normal = 0;
  for (const Take& t : takes)
    if (t.style == "normal") take_speed += mean_speed(t.motion, hand) / 0.01, ++normal;
  take_speed /= normal;
  MotionModel without = model;
  without.detail = {};
  const Motion with_detail = model.synthesize(0.0), plain = without.synthesize(0.0);
  EXPECT_GT(mean_speed(with_detail, hand), 0.7 * take_speed);
  EXPECT_LT(mean_speed(plain, hand), 0.6 * take_speed);
  Motion metres = with_detail;
  metres.positions *= metres.metres_per_unit;
  const Matrix bones = bone_lengths(metres);
  for (int j = 1; j < model.skeleton.joint_count(); ++j)
    if (model.rigid[j]) {
      EXPECT_LT((bones.col(j).array() - model.bone_lengths[j]).abs().maxCoeff(), 1e-9) << j;
    }
  EXPECT_LE(joint_speeds(metres).maxCoeff(), 1.2 * model.max_joint_speed);

  // Calibrated (a measured variant), each donor's own gain brings the hands at its
  // strength at least as near its class's mean hand speed as every donor at 1 would.
  MotionModelTrainer calibrating = keyframes;
  calibrating.calibrate_donor_gains = true;
  const MotionModel calibrated_model = train_motion_models(takes, calibrating).models.at(0);
  ASSERT_FALSE(calibrated_model.detail.empty());
  MotionModel at_one = calibrated_model;
  for (DetailDonor& d : at_one.detail.donors) d.gain = 1.0;
  bool calibrated = false;
  for (std::size_t d = 0; d < calibrated_model.detail.donors.size(); ++d) {
    const DetailDonor& donor = calibrated_model.detail.donors[d];
    calibrated = calibrated || donor.gain != 1.0;
    const double s = donor.strength;
    // the donor's class: the level of the takes nearest its strength
    const std::string style = s < -0.5 ? "exhausted" : s < 0.5 ? "normal" : "active";
    std::vector<MotionMetrics> takes_of_class;
    for (const Take& t : takes)
      if (t.style == style) takes_of_class.push_back(motion_metrics(t.motion));
    const double target = mean_metrics(takes_of_class).group_speed(JointGroup::Hands);
    const auto error = [&](const MotionModel& m) {
      return std::abs(std::log(motion_metrics(m.synthesize_unchecked(s)).group_speed(JointGroup::Hands) / target));
    };
    EXPECT_LE(error(calibrated_model), error(at_one) + 1e-12) << "donor " << d;
  }
  EXPECT_TRUE(calibrated) << "no donor's gain moved from 1";

  const auto path = std::filesystem::temp_directory_path() / "emotune_detail_model.yml";
  save_motion_model(path.string(), model);
  const MotionModel loaded = load_motion_model(path.string());
  EXPECT_EQ(loaded.detail.gain, model.detail.gain);
  ASSERT_EQ(loaded.detail.donors.size(), model.detail.donors.size());
  EXPECT_EQ(loaded.detail.donors[3].residual, model.detail.donors[3].residual);
  EXPECT_EQ(loaded.synthesize(0.4).positions, model.synthesize(0.4).positions);
  std::string text((std::istreambuf_iterator<char>(std::ifstream(path).rdbuf())), std::istreambuf_iterator<char>());
  ASSERT_NE(text.find("version: 8"), std::string::npos);
  // A version-6 file has no donor gains: every donor at 1.
  std::string version6 = text;
  version6.replace(version6.find("version: 8"), 10, "version: 6");
  std::ofstream(path) << version6;
  for (const DetailDonor& d : load_motion_model(path.string()).detail.donors) EXPECT_EQ(d.gain, 1.0);
  text.replace(text.find("version: 8"), 10, "version: 5");
  std::ofstream(path) << text;
  const MotionModel version5 = load_motion_model(path.string());
  EXPECT_TRUE(version5.detail.empty());
  EXPECT_EQ(version5.synthesize(0.0).positions, plain.positions);
  std::filesystem::remove(path);
}
