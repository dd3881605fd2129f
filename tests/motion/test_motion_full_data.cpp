// Full-data checks on ../shared/data/mocap (skipped with a message without it).
#include <gtest/gtest.h>

#include <filesystem>

#include "emotune/motion/motion.h"
#include "emotune/motion/motion_evaluation.h"
#include "emotune/motion/motion_training.h"
#include "emotune/motion/ptd.h"
#include "../test_support.h"

using namespace emotune::motion;
namespace fs = std::filesystem;

namespace {
// The bandai2-energy takes (the caller has checked that the data are there).
std::vector<Take> energy_takes() {
  std::vector<LoadFailure> failures;
  return load_takes({(emotune::test::shared_data_dir() / "mocap/bandai2-energy").string()}, 0, &failures);
}
}  // namespace

TEST(MotionFullData, EveryBandaiFileRoundTripsThroughTheWriter) {
  EMOTUNE_REQUIRE_SHARED_DATA("mocap");
  const fs::path mocap = emotune::test::shared_data_dir() / "mocap";
  const fs::path out = fs::temp_directory_path() / "emotune_roundtrip.bvh";
  int files = 0;
  for (const char* set : {"bandai1", "bandai2-energy"}) {
    for (const auto& entry : fs::directory_iterator(mocap / set)) {
      if (entry.path().extension() != ".bvh") continue;
      const Motion m = load_motion(entry.path().string());
      save_motion(out.string(), m);  // rotations solved from the positions
      const Motion again = load_motion(out.string());
      ASSERT_EQ(again.frame_count(), m.frame_count()) << entry.path();
      EXPECT_LT((again.positions - m.positions).cwiseAbs().maxCoeff(), 1e-4) << entry.path();
      ++files;
    }
  }
  EXPECT_EQ(files, 53 + 240);
  fs::remove(out);
}

TEST(MotionFullData, ReadsTheBmlClip) {
  EMOTUNE_REQUIRE_SHARED_DATA("mocap");
  const Motion m = read_ptd((emotune::test::shared_data_dir() / "mocap/bml/ale_walk_nu_1_fin.ptd").string());
  EXPECT_EQ(m.frame_count(), 1500);
  EXPECT_TRUE(m.positions.allFinite());
}

TEST(MotionFullData, EnergyModelsRankHeldOutTakesAndSynthesizeSanely) {
  EMOTUNE_REQUIRE_SHARED_DATA("mocap");
  std::vector<LoadFailure> failures;
  const auto takes =
      load_takes({(emotune::test::shared_data_dir() / "mocap/bandai2-energy").string()}, 0, &failures);
  ASSERT_TRUE(failures.empty());
  ASSERT_EQ(takes.size(), 240u);
  const MotionModelTrainer trainer;
  const auto features = trainer.features(takes);
  RankingProtocol protocol;
  protocol.repeats = 1;
  protocol.pair_fractions = {0.5};
  protocol.pca_components = {40};
  for (const auto& r : heldout_ranking(takes, features, *find_emotion_scale("energy"), trainer, protocol))
    if (r.method == "ranker per-action") {
      EXPECT_GT(r.accuracy, 0.9) << r.action;
    }
  const TrainingResult result = train_motion_models(takes, trainer);
  ASSERT_EQ(result.models.size(), 4u);
  for (const auto& m : result.models) {
    const StrengthResponse r = strength_response(m);
    EXPECT_TRUE(r.finite) << m.action;
    EXPECT_LT(r.worst_bone_error, 0.01) << m.action;
    EXPECT_GT(r.rho_wrist_speed, 0.5) << m.action;
  }
}

// Held-out synthesis on split 1 against the mean motion of the take's class (no detail),
// decoded through the keyframes (docs/EVALUATION.md, Motion: model / class mean 2.14 /
// 2.13, 22.20 / 22.73, 24.33 / 25.76, 3.64 / 4.03 cm). The exemplars play real takes,
// which a blurred class mean matches about as well where a motion is one slow gesture
// (raise-up): there the model stays within 2 % of it; the run, the walk and the wave,
// whose steps and cycles DTW aligns, beat it (the wave also the class mean with the
// keyframe detail, 3.75).
TEST(MotionFullData, HeldOutSynthesisBeatsTheClassMeanWhereItCycles) {
  EMOTUNE_REQUIRE_SHARED_DATA("mocap");
  const std::vector<Take> takes = energy_takes();
  ASSERT_EQ(takes.size(), 240u);
  const MotionModelTrainer trainer;
  const auto errors = heldout_synthesis_error(takes, trainer.features(takes), *find_emotion_scale("energy"), trainer, 1);
  ASSERT_EQ(errors.size(), 4u);
  for (const auto& e : errors) {
    EXPECT_EQ(e.takes, 30) << e.action;
    EXPECT_LT(e.model, (e.action == "raise-up-both-hands" ? 1.02 : 1.0) * e.class_mean)
        << e.action << ": model " << 100 * e.model << " cm, class mean " << 100 * e.class_mean << " cm";
    if (e.action == "wave-both-hands") {
      EXPECT_LT(e.model, e.class_mean_detail);
    }
  }
}

// The expressiveness goal held out: for each action a model trained on one half of its
// takes (split 1) synthesizes within 15 % of the other half's class means at strengths 0
// and 1, every quantity monotone between (docs/EVALUATION.md, Motion).
TEST(MotionFullData, HeldOutSynthesisMeetsTheExpressivenessGoal) {
  EMOTUNE_REQUIRE_SHARED_DATA("mocap");
  const std::vector<Take> takes = energy_takes();
  ASSERT_EQ(takes.size(), 240u);
  const MotionModelTrainer trainer;
  const auto rows = heldout_expressiveness(takes, trainer.features(takes), *find_emotion_scale("energy"), trainer, 1);
  ASSERT_EQ(rows.size(), 4u);
  for (const Expressiveness& e : rows)
    for (int q = 0; q < kExpressivenessQuantities; ++q) {
      for (const ExpressivenessAt& at : e.at)
        EXPECT_TRUE(at.within_goal(q)) << e.action << " " << expressiveness_quantity_name(q) << " at " << at.strength
                                       << ": " << at.ratio(q) << " of the class mean";
      EXPECT_TRUE(e.monotone[q]) << e.action << " " << expressiveness_quantity_name(q) << " not monotone";
    }
}

// Leave one action out on bandai1, the pooled ranker's scaling chosen on the nine
// training actions only: Happiness >= 95 % of the held-out action's pairs, Anger 100 %.
TEST(MotionFullData, Bandai1LeaveOneActionOutOrdersHappinessAndAnger) {
  EMOTUNE_REQUIRE_SHARED_DATA("mocap");
  std::vector<LoadFailure> failures;
  const auto takes = load_takes({(emotune::test::shared_data_dir() / "mocap/bandai1").string()}, 0, &failures);
  ASSERT_EQ(takes.size(), 53u);
  const MotionModelTrainer trainer;
  ASSERT_EQ(trainer.ranker_scaling, RankerScaling::Chosen);
  const auto features = trainer.features(takes);
  for (const auto& [emotion, goal, pairs] : {std::tuple{"happiness", 0.95, 39}, std::tuple{"anger", 1.0, 13}}) {
    const auto rows = leave_one_action_out(takes, features, *find_emotion_scale(emotion), trainer);
    ASSERT_FALSE(rows.empty());
    const RankingResult* all = nullptr;
    for (const auto& r : rows)
      if (r.action == "all" && r.method == "ranker pooled") all = &r;
    ASSERT_NE(all, nullptr) << emotion;
    EXPECT_EQ(all->test_pairs, pairs) << emotion;
    EXPECT_GE(all->accuracy, goal) << emotion;
  }
}

// Synthesis follows the data. Energy: the mean wrist speed rises and the motion gets
// shorter with strength, Spearman |rho| >= 0.9 for every action. Anger: going from
// strength 0 (normal) to 1 (angry) changes the wrist speed the way the action's takes do
// for all 10 bandai1 actions, monotonically (|rho| >= 0.9 in the data's direction) for all
// 10, and the duration for at least 9 (docs/EVALUATION.md: bye's duration is flat in the
// data, 3.67 -> 3.63 s, a recording length rather than an effect of anger).
TEST(MotionFullData, SynthesisFollowsTheDataAsEmotionGrows) {
  EMOTUNE_REQUIRE_SHARED_DATA("mocap");
  const fs::path mocap = emotune::test::shared_data_dir() / "mocap";
  int anger_models = 0, anger_agree = 0, anger_monotone = 0, anger_duration = 0;
  for (const char* set : {"bandai1", "bandai2-energy"}) {  // one training set per folder, as train-motion
    std::vector<LoadFailure> failures;
    const auto takes = load_takes({(mocap / set).string()}, 0, &failures);
    ASSERT_TRUE(failures.empty());
    const TrainingResult result = train_motion_models(takes, MotionModelTrainer{});
    for (const auto& m : result.models) {
      if (m.emotion == "happiness") continue;
      const StrengthResponse r = strength_response(m);
      EXPECT_TRUE(r.finite) << m.action;
      EXPECT_LT(r.worst_bone_error, 0.01) << m.action;
      EXPECT_LE(r.peak_joint_speed, r.speed_limit) << m.emotion << " " << m.action;
      if (m.emotion == "energy") {
        EXPECT_GE(r.rho_wrist_speed, 0.9) << m.action;
        EXPECT_LE(r.rho_duration, -0.9) << m.action;
        continue;
      }
      const ClassMotion data = class_motion(takes, *find_emotion_scale("anger"), m.action);
      const double at0 = r.wrist_speed[5], at1 = r.wrist_speed[15];  // strengths -0.5 + 0.1 i
      ASSERT_NEAR(r.strengths[5], 0.0, 1e-9);
      ASSERT_NEAR(r.strengths[15], 1.0, 1e-9);
      const double direction = data.strongest_wrist_speed > data.neutral_wrist_speed ? 1.0 : -1.0;
      ++anger_models;
      anger_agree += (at1 - at0) * direction > 0;
      anger_monotone += r.rho_wrist_speed * direction >= 0.9;
      anger_duration += r.rho_duration * (data.strongest_duration > data.neutral_duration ? 1.0 : -1.0) >= 0.9;
    }
  }
  EXPECT_EQ(anger_models, 10);
  EXPECT_EQ(anger_agree, 10);
  EXPECT_EQ(anger_monotone, 10);
  EXPECT_GE(anger_duration, 9);
}
