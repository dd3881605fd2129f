// BVH files as they come from other tools: units and up axis from the skeleton, a leading
// reference pose, zero-length bones, fingers, format variations, and hostile headers.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

#include "emotune/motion/bvh.h"
#include "emotune/motion/floor_contact.h"
#include "emotune/motion/motion.h"
#include "emotune/motion/motion_dataset.h"
#include "emotune/motion/motion_error.h"
#include "emotune/motion/motion_evaluation.h"
#include "emotune/motion/motion_training.h"
#include "emotune/motion/normalization.h"
#include "emotune/motion/ptd.h"
#include "emotune/motion/take_labels.h"
#include "real_format_bvh.h"

using namespace emotune::motion;
using emotune::test::BvhStyle;
using emotune::test::cmu_like_joints;
using emotune::test::mixamo_like_joints;
using emotune::test::real_format_walk;

namespace {

constexpr double kAsf = 0.0254 / 0.45;

// The motion read back from the file text, as load_motion reads it.
Motion read_back(const BvhFile& bvh, MotionReadReport* report, const MotionReadOptions& options = {}) {
  return motion_from_bvh(parse_bvh(format_bvh(bvh), "take.bvh"), options, report);
}

// Largest distance (m) between two motions' joints, both converted to metres.
double largest_difference_m(const Motion& a, const Motion& b) {
  return (a.positions * a.metres_per_unit - b.positions * b.metres_per_unit).cwiseAbs().maxCoeff();
}

std::filesystem::path scratch(const std::string& name) {
  const auto dir = std::filesystem::temp_directory_path() / ("emotune_real_bvh_" + name);
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  return dir;
}

}  // namespace

TEST(RealFormatBvh, CmuLikeReadsInAsfUnitsWithItsTPoseLeftOut) {
  BvhStyle style;
  style.metres_per_unit = kAsf;
  style.t_pose_first = true;
  const BvhFile cmu = real_format_walk(cmu_like_joints(), 61, style);
  ASSERT_EQ(cmu.skeleton.joint_count(), 31);
  MotionReadReport report;
  const Motion m = read_back(cmu, &report);
  EXPECT_EQ(report.units.unit.name, "asf") << report.units.unit_reason;
  EXPECT_FALSE(report.units.unit_unsure);
  EXPECT_EQ(up_axis_name(report.units.up), "+Y") << report.units.up_reason;
  EXPECT_FALSE(report.units.up_unsure);
  EXPECT_TRUE(report.reference_pose_left_out);
  EXPECT_EQ(m.frame_count(), 60);

  // The same walk written in metres without the T-pose: the same positions in metres.
  BvhStyle metres_style;
  metres_style.metres_per_unit = 1.0;
  BvhFile metres = real_format_walk(cmu_like_joints(), 61, metres_style);
  metres.channels = Eigen::MatrixXd(metres.channels.bottomRows(60));
  MotionReadReport metres_report;
  const Motion reference = read_back(metres, &metres_report);
  EXPECT_EQ(metres_report.units.unit.name, "m");
  EXPECT_FALSE(metres_report.reference_pose_left_out);
  EXPECT_LT(largest_difference_m(m, reference), 1e-6);
  // The hands move at a walker's speed in metres (not a 25 cm person's 0.15 m/s).
  EXPECT_GT(mean_wrist_speed(rescaled(m, 1.0)), 0.8);

  MotionReadOptions keep;
  keep.keep_first_frame = true;
  EXPECT_EQ(read_back(cmu, &report, keep).frame_count(), 61);
  EXPECT_FALSE(report.reference_pose_left_out);
}

TEST(RealFormatBvh, AMotionStartingAtRestIsNotCut) {
  // Frame 1 is the rest pose but the motion moves on from it smoothly: nothing to leave out.
  BvhStyle style;
  style.metres_per_unit = kAsf;
  BvhFile bvh = real_format_walk(cmu_like_joints(), 40, style);
  for (Eigen::Index c = 3; c < bvh.channels.cols(); ++c) bvh.channels(0, c) = 0.0;
  for (Eigen::Index f = 1; f < 40; ++f) bvh.channels.row(f).tail(bvh.channels.cols() - 3) *= std::min(1.0, f / 20.0);
  MotionReadReport report;
  EXPECT_EQ(read_back(bvh, &report).frame_count(), 40);
  EXPECT_FALSE(report.reference_pose_left_out);
}

TEST(RealFormatBvh, InchesZUpDecimetresAndMixamoCentimetres) {
  struct Case {
    std::vector<emotune::test::RealJoint> joints;
    double unit;
    bool z_up;
    const char* name;
    const char* up;
  };
  const std::vector<Case> cases = {{cmu_like_joints(), 0.0254, false, "in", "+Y"},
                                   {mixamo_like_joints(), 0.0254, false, "in", "+Y"},
                                   {mixamo_like_joints(), 0.1, true, "dm", "+Z"},
                                   {cmu_like_joints(), 0.1, true, "dm", "+Z"},
                                   {mixamo_like_joints(), 0.01, false, "cm", "+Y"},
                                   {mixamo_like_joints(), 0.001, true, "mm", "+Z"},
                                   {mixamo_like_joints(), 1.0, false, "m", "+Y"}};
  for (const auto& c : cases) {
    BvhStyle style;
    style.metres_per_unit = c.unit;
    style.z_up = c.z_up;
    MotionReadReport report;
    const Motion m = read_back(real_format_walk(c.joints, 30, style), &report);
    EXPECT_EQ(report.units.unit.name, c.name) << report.units.unit_reason;
    EXPECT_EQ(up_axis_name(report.units.up), c.up) << report.units.up_reason;
    EXPECT_FALSE(report.units.unit_unsure || report.units.up_unsure);
    // Turned to Y up and scaled: the positions of the metre, Y-up file.
    BvhStyle metres;
    metres.metres_per_unit = 1.0;
    MotionReadReport ignored;
    EXPECT_LT(largest_difference_m(m, read_back(real_format_walk(c.joints, 30, metres), &ignored)), 1e-6) << c.name;
  }
  EXPECT_EQ(mixamo_like_joints().size(), 65u);
}

TEST(RealFormatBvh, GivenUnitsAndUpAxisOverrideTheDetection) {
  BvhStyle style;
  style.metres_per_unit = kAsf;
  MotionReadOptions options;
  LengthUnit cm;
  ASSERT_TRUE(parse_length_unit("cm", &cm));
  UpAxis z;
  ASSERT_TRUE(parse_up_axis("z", &z));
  options.unit = cm;
  options.up = z;
  MotionReadReport report;
  const Motion m = read_back(real_format_walk(cmu_like_joints(), 10, style), &report, options);
  EXPECT_DOUBLE_EQ(m.metres_per_unit, 0.01);
  EXPECT_TRUE(report.unit_given && report.up_given);
  EXPECT_EQ(up_axis_name(report.units.up), "+Z");
  LengthUnit number;
  EXPECT_TRUE(parse_length_unit("0.0254", &number));
  EXPECT_DOUBLE_EQ(number.metres, 0.0254);
  EXPECT_FALSE(parse_length_unit("furlong", &number));
  EXPECT_FALSE(parse_length_unit("-1", &number));
  EXPECT_FALSE(parse_up_axis("w", &z));
  EXPECT_TRUE(parse_up_axis("-Y", &z));
  EXPECT_EQ(rotation_to_y_up(z) * Eigen::Vector3d(0, -1, 0), Eigen::Vector3d(0, 1, 0));
}

TEST(RealFormatBvh, SmallSkeletonsAreReportedUnsure) {
  // A rig with legs of 4 units in metres-sized proportions of nothing human: unsure, said.
  const std::string text =
      "HIERARCHY\nROOT Hips\n{\nOFFSET 0 0 0\nCHANNELS 6 Xposition Yposition Zposition Zrotation Xrotation Yrotation\n"
      "JOINT Knee\n{\nOFFSET 0 -0.02 0\nCHANNELS 3 Zrotation Xrotation Yrotation\nJOINT Foot\n{\nOFFSET 0 -0.02 0\n"
      "CHANNELS 3 Zrotation Xrotation Yrotation\nEnd Site\n{\nOFFSET 0 0 0.01\n}\n}\n}\n}\nMOTION\nFrames: 2\n"
      "Frame Time: 0.1\n0 0 0 0 0 0 0 0 0 0 0 0\n0 0 0 0 0 0 0 0 0 0 0 0\n";
  MotionReadReport report;
  motion_from_bvh(parse_bvh(text, "toy.bvh"), {}, &report);
  EXPECT_TRUE(report.units.unit_unsure) << report.units.unit_reason;
  EXPECT_TRUE(report.units.up_unsure);
  EXPECT_EQ(report.warnings.size(), 2u);
}

TEST(RealFormatBvh, AcceptsBlankLinesAndOneExtraFrameLineWithAWarning) {
  const std::string hierarchy = "HIERARCHY\nROOT a\n{\nOFFSET 0 0 0\nCHANNELS 1 Xposition\n}\n";
  const BvhFile blank = parse_bvh(hierarchy + "MOTION\n\nFrames: 2\n\nFrame Time: 0.1\n1\n2\n", "blank.bvh");
  EXPECT_EQ(blank.channels.rows(), 2);
  ASSERT_EQ(blank.warnings.size(), 2u);
  EXPECT_NE(blank.warnings[0].find("blank line after MOTION"), std::string::npos);
  EXPECT_NE(blank.warnings[1].find("blank line after Frames:"), std::string::npos);

  const BvhFile extra = parse_bvh(hierarchy + "MOTION\nFrames: 2\nFrame Time: 0.1\n1\n2\n3\n", "extra.bvh");
  EXPECT_EQ(extra.channels.rows(), 2);
  EXPECT_EQ(extra.channels(1, 0), 2.0);
  ASSERT_EQ(extra.warnings.size(), 1u);
  EXPECT_NE(extra.warnings[0].find("one frame line more than Frames: 2"), std::string::npos);
  EXPECT_THROW(parse_bvh(hierarchy + "MOTION\nFrames: 2\nFrame Time: 0.1\n1\n2\n3\n4\n", "two.bvh"), MotionFormatError);
  EXPECT_THROW(parse_bvh(hierarchy + "MOTION\nFrames: 2\nFrame Time: 0.1\n1\n2\n3 4\n", "wide.bvh"), MotionFormatError);
}

TEST(RealFormatBvh, AHierarchy20000DeepIsReadWrittenAndMeasured) {
  const std::string text = emotune::test::deep_chain_bvh(20000);
  const BvhFile bvh = parse_bvh(text, "deep.bvh");
  ASSERT_EQ(bvh.skeleton.joint_count(), 20000);
  EXPECT_EQ(bvh.skeleton.joints.back().parent, 19998);
  const BvhFile again = parse_bvh(format_bvh(bvh), "again.bvh");
  EXPECT_TRUE(same_hierarchy(bvh.skeleton, again.skeleton));
  const Motion m = motion_from_bvh(bvh);
  EXPECT_NEAR(m.position(1, 19999).y(), 19999.0, 1e-6);
  EXPECT_EQ(rigid_bones(m).size(), 20000u);
  const Take take = make_take("deep.bvh", {"stand", "normal"}, m, Vector());
  EXPECT_EQ(take.motion.joint_count(), 20000);
}

TEST(RealFormatBvh, HugeFrameCountsAreRefusedWithoutAllocatingThem) {
  const std::string hierarchy = "HIERARCHY\nROOT a\n{\nOFFSET 0 0 0\nCHANNELS 3 Xposition Yposition Zposition\n}\n";
  auto refused = [&](const std::string& count, const std::string& message) {
    try {
      parse_bvh(hierarchy + "MOTION\nFrames: " + count + "\nFrame Time: 0.1\n1 2 3\n", "huge.bvh");
      ADD_FAILURE() << count << " accepted";
    } catch (const MotionFormatError& e) {
      EXPECT_NE(std::string(e.what()).find(message), std::string::npos) << e.what();
    }
  };
  // Storage for one frame (what the file holds), then the truncated-file message.
  refused("1000000000", "file ends early (truncated?): 1 of 1000000000 frames");
  refused("3000000000", "Frames: 3000000000 is more than 2147483647 frames");
  refused("100000000000000000000", "Frames: 100000000000000000000 is more than 2147483647 frames");
  // A count the file holds, with lines missing, is still the truncated-file message.
  try {
    parse_bvh(hierarchy + "MOTION\nFrames: 3\nFrame Time: 0.1\n1 2 3\n4 5 6 7 8 9 10 11 12\n", "short.bvh");
    FAIL();
  } catch (const MotionFormatError& e) {
    EXPECT_NE(std::string(e.what()).find("has 9 values"), std::string::npos) << e.what();
  }
  EXPECT_THROW(parse_bvh("HIERARCHY\nROOT a\n{\nOFFSET 0 0 0\nCHANNELS 0\n}\nMOTION\nFrames: 5\nFrame Time: 0.1\n", "none.bvh"),
               MotionFormatError);

  const auto dir = scratch("ptd");
  const auto path = (dir / "huge.ptd").string();
  for (const auto& [count, message] : {std::pair<std::string, std::string>{"1000000000", "0 of 1000000000 frames"},
                                       {"3000000000", "frame count 3000000000 is more than 2147483647"}}) {
    std::ofstream(path) << count << "\n" << std::string(45 * 2, ' ') << "\n";
    try {
      read_ptd(path);
      ADD_FAILURE() << count << " accepted";
    } catch (const MotionFormatError& e) {
      EXPECT_NE(std::string(e.what()).find(message), std::string::npos) << e.what();
    }
  }
  std::filesystem::remove_all(dir);
}

TEST(RealFormatBvh, ValuesThatOverflowAreNotFiniteTakes) {
  const std::string text =
      "HIERARCHY\nROOT a\n{\nOFFSET 0 0 0\nCHANNELS 3 Xposition Yposition Zposition\nJOINT b\n{\nOFFSET 0 1 0\n"
      "CHANNELS 0\n}\n}\nMOTION\nFrames: 2\nFrame Time: 0.1\n1e300 0 0\n-1e300 0 0\n";
  const Motion m = motion_from_bvh(parse_bvh(text, "big.bvh"));
  EXPECT_TRUE(m.positions.allFinite());
  EXPECT_FALSE(joint_speeds(m).allFinite());
  try {
    make_take("big.bvh", {"walk", "normal"}, m, Vector());
    FAIL();
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("not finite"), std::string::npos) << e.what();
  }
}

TEST(RealFormatBvh, FingersAreNotWrists) {
  BvhStyle style;
  const Motion m = read_back(real_format_walk(mixamo_like_joints(), 5, style), nullptr);
  const std::vector<int> wrists = wrist_joints(m.skeleton);
  ASSERT_EQ(wrists.size(), 2u);
  EXPECT_EQ(m.skeleton.joints[wrists[0]].name, "mixamorig:LeftHand");
}

TEST(RealFormatBvh, AToeEndJointIsNotAnotherLeg) {
  const Motion m = read_back(real_format_walk(mixamo_like_joints(), 5, BvhStyle{}), nullptr);
  const std::vector<Leg> legs = find_legs(m.skeleton);
  ASSERT_EQ(legs.size(), 2u);
  EXPECT_EQ(m.skeleton.joints[legs[0].hip].name, "mixamorig:LeftUpLeg");
  EXPECT_EQ(m.skeleton.joints[legs[0].toe].name, "mixamorig:LeftToeBase");
}

TEST(RealFormatBvh, LabelsComeFromACsv) {
  const auto dir = scratch("labels");
  const auto csv = (dir / "takes.csv").string();
  std::ofstream(csv) << "File,Action,Class,notes\n\"take 1.bvh\",walk,Happy,\"a, b\"\ntake2.bvh,walk,normal,\n\n";
  const auto labels = read_take_labels(csv);
  ASSERT_EQ(labels.size(), 2u);
  EXPECT_EQ(labels.at("take 1.bvh").style, "happy");
  EXPECT_EQ(labels.at("take2.bvh").action, "walk");

  std::ofstream(csv) << "file,action,emotion,strength\na.bvh,wave,energy,-1\nb.bvh,wave,anger,1\nc.bvh,wave,happiness,0\n";
  const auto by_strength = read_take_labels(csv);
  EXPECT_EQ(by_strength.at("a.bvh").style, "exhausted");
  EXPECT_EQ(by_strength.at("b.bvh").style, "angry");
  EXPECT_EQ(by_strength.at("c.bvh").style, "normal");

  auto refused = [&](const std::string& content, const std::string& message) {
    std::ofstream(csv) << content;
    try {
      read_take_labels(csv);
      ADD_FAILURE() << content;
    } catch (const std::runtime_error& e) {
      EXPECT_NE(std::string(e.what()).find(message), std::string::npos) << e.what();
      EXPECT_NE(std::string(e.what()).find(csv), std::string::npos);
    }
  };
  refused("file,action\na.bvh,walk\n", "needs the columns file, action and class");
  refused("file,action,class\na.bvh,walk,grumpy\n", ":2: class 'grumpy' is on no emotion scale");
  refused("file,action,emotion,strength\na.bvh,walk,anger,0.5\n", "strength '0.5' is not a class of anger (normal 0, angry 1)");
  refused("file,action,class\na.bvh,walk,happy\na.bvh,walk,sad\n", ":3: file 'a.bvh' is labelled twice");
  refused("file,action,class\na.bvh,,happy\n", "empty action");
  std::filesystem::remove_all(dir);
}

TEST(RealFormatBvh, ModelsTrainOnACmuLikeSkeletonAndSynthesizeOnIt) {
  // Energy classes by speed and swing on CMU's skeleton (zero-length bones, ASF units,
  // T-pose first frames), read through files as train-motion reads them.
  const auto dir = scratch("cmu_train");
  const char* styles[] = {"exhausted", "normal", "active"};
  for (int level = 0; level < 3; ++level)
    for (int i = 0; i < 4; ++i) {
      BvhStyle style;
      style.metres_per_unit = kAsf;
      style.t_pose_first = true;
      style.speed = 0.7 + 0.35 * level + 0.03 * i;
      style.amplitude = 0.6 + 0.4 * level;
      style.phase = 0.7 * i;
      write_bvh((dir / ("dataset-7_walk_" + std::string(styles[level]) + "_00" + std::to_string(i) + ".bvh")).string(),
                real_format_walk(cmu_like_joints(), 61 + 5 * i, style));
    }
  std::vector<LoadFailure> failures;
  const std::vector<Take> takes = load_takes({dir.string()}, 1, &failures);
  EXPECT_TRUE(failures.empty());
  ASSERT_EQ(takes.size(), 12u);
  for (const auto& t : takes) {
    EXPECT_TRUE(t.reading.reference_pose_left_out) << t.path << " " << t.reading.units.unit_reason;
    EXPECT_DOUBLE_EQ(t.source_metres_per_unit, kAsf);
  }
  const TrainingResult result = train_motion_models(takes, MotionModelTrainer{});
  for (const auto& s : result.skipped) ADD_FAILURE() << s;
  ASSERT_EQ(result.models.size(), 1u);
  const MotionModel& model = result.models[0];
  const Skeleton& cmu = takes[0].motion.skeleton;
  const int hips = cmu.find("Hips"), hip_joint = cmu.find("LHipJoint"), hand = cmu.find("LeftHand");
  double slow = 0, fast = 0;
  for (double s : {0.0, 1.0}) {
    Motion m = model.synthesize(s);
    ASSERT_TRUE(m.positions.allFinite()) << s;
    EXPECT_EQ(m.joint_count(), 31);
    EXPECT_DOUBLE_EQ(m.metres_per_unit, kAsf);
    EXPECT_TRUE(same_hierarchy(m.skeleton, cmu));
    // Zero-length bones stay zero; the leg keeps its length.
    EXPECT_LT((m.positions.middleCols<3>(3 * hip_joint) - m.positions.middleCols<3>(3 * hips)).cwiseAbs().maxCoeff(), 1e-9);
    const Matrix lengths = bone_lengths(m) * kAsf;
    EXPECT_NEAR(lengths.col(cmu.find("LeftLeg")).mean(), model.bone_lengths[cmu.find("LeftLeg")], 1e-3);
    m.positions *= kAsf;
    (s == 0 ? slow : fast) = joint_speeds(m).col(hand).mean();
  }
  EXPECT_LT(slow, fast);
  // The BVH written from it reads back on its own skeleton with the same unit.
  const auto out = (dir / "synth.bvh").string();
  save_motion(out, model.synthesize(0.5));
  MotionReadReport report;
  const Motion back = load_motion(out, {}, &report);
  EXPECT_EQ(report.units.unit.name, "asf") << report.units.unit_reason;
  EXPECT_TRUE(same_hierarchy(back.skeleton, cmu));
  std::filesystem::remove_all(dir);
}
