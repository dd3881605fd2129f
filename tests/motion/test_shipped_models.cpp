// Every shipped model (resources/motion, committed) at every strength in [-0.5, 1.5]:
// no joint faster than 1.2 x the fastest joint of its training takes, no NaN, bones kept;
// each has its tempo, every energy model's wrists speed up with strength (rho >= 0.9), and
// no foot goes below the floor of its training takes.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <iterator>
#include <stdexcept>

#include "emotune/motion/motion_model_io.h"
#include "emotune/motion/floor_contact.h"
#include "emotune/motion/motion_evaluation.h"
#include "emotune/motion/motion_model.h"
#include "emotune/motion/motion_response.h"
#include "../test_support.h"

using namespace emotune::motion;
namespace fs = std::filesystem;

namespace {
// A shipped (version-8) model file read as the older `version` says (its newer keys ignored).
MotionModel load_as_version(const fs::path& file, int version) {
  std::string text((std::istreambuf_iterator<char>(std::ifstream(file).rdbuf())), std::istreambuf_iterator<char>());
  const std::size_t at = text.find("version: 8");
  if (at == std::string::npos) throw std::runtime_error(file.string() + " is not a version-8 file");
  text.replace(at, 10, "version: " + std::to_string(version));
  const fs::path old_file =
      fs::temp_directory_path() / ("emotune_" + file.stem().string() + "_version" + std::to_string(version) + ".yml");
  std::ofstream(old_file) << text;
  MotionModel old = load_motion_model(old_file.string());
  fs::remove(old_file);
  return old;
}
}  // namespace

TEST(ShippedModels, SynthesisStaysWithinTheTrainingSpeed) {
  const fs::path dir = emotune::test::shipped("motion");
  int models = 0;
  for (const auto& entry : fs::directory_iterator(dir)) {
    if (entry.path().extension() != ".yml") continue;
    const MotionModel model = load_motion_model(entry.path().string());
    ++models;
    ASSERT_GT(model.max_joint_speed, 0.0) << entry.path();
    const StrengthResponse r = strength_response(model);
    EXPECT_TRUE(r.finite) << entry.path();
    EXPECT_LE(r.peak_joint_speed, r.speed_limit) << entry.path() << ": peak joint speed " << r.peak_joint_speed
                                                 << " m/s, training maximum " << model.max_joint_speed << " m/s";
    EXPECT_LT(r.worst_bone_error, 0.01) << entry.path();
    EXPECT_EQ(model.tempo.line.output_dimension(), 1) << entry.path() << ": no tempo (a version-1 file: retrain)";
    ASSERT_TRUE(model.floor.has_value()) << entry.path() << ": no floor (a version-4 file: retrain)";
    for (double s : {-0.5, 0.0, 0.5, 1.0, 1.5}) {
      const Motion m = model.synthesize(s);
      EXPECT_GE(lowest_foot_height(m.positions * m.metres_per_unit, find_legs(m.skeleton)), model.floor->height - 1e-9)
          << entry.path() << " at strength " << s;
    }
    if (model.emotion == "energy") {
      EXPECT_GE(r.rho_wrist_speed, 0.9) << entry.path();
    }
  }
  if (models == 0) GTEST_SKIP() << "SKIPPED: " << dir << " holds no shipped models";
  EXPECT_EQ(models, 24);
}

// The same energy walk read as a version-4 file (no floor) puts its feet through the floor
// its takes stand on: what keep_feet_above_floor is for.
TEST(ShippedModels, WithoutTheFloorTheWalkSinksIntoIt) {
  const fs::path file = emotune::test::shipped("motion/energy_walk.yml");
  if (!fs::exists(file)) GTEST_SKIP() << "SKIPPED: " << file << " is not there";
  const MotionModel model = load_motion_model(file.string());
  const MotionModel old = load_as_version(file, 4);
  EXPECT_FALSE(old.floor.has_value());
  const Motion sinking = old.synthesize(0.0), standing = model.synthesize(0.0);
  const auto legs = find_legs(model.skeleton);
  EXPECT_LT(lowest_foot_height(sinking.positions * sinking.metres_per_unit, legs), model.floor->height - 0.02);
  EXPECT_GE(lowest_foot_height(standing.positions * standing.metres_per_unit, legs), model.floor->height - 1e-9);
}

// The shipped wave keeps its detail (docs/EVALUATION.md, Motion): its hands move about
// twice as fast at strength 0 as without it (0.59 against 0.29 m/s; the normal takes
// 0.78-0.85), and the same file read as version 5 has no detail.
TEST(ShippedModels, TheWaveWavesWithItsDetail) {
  const fs::path file = emotune::test::shipped("motion/energy_wave-both-hands.yml");
  if (!fs::exists(file)) GTEST_SKIP() << "SKIPPED: " << file << " is not there";
  const MotionModel model = load_motion_model(file.string());
  ASSERT_FALSE(model.detail.empty());
  const MotionModel old = load_as_version(file, 5);
  EXPECT_TRUE(old.detail.empty());
  Motion waving = model.synthesize(0.0), holding = old.synthesize(0.0);
  waving.positions *= waving.metres_per_unit;
  holding.positions *= holding.metres_per_unit;
  EXPECT_GT(mean_wrist_speed(waving), 1.5 * mean_wrist_speed(holding));
}

// The expressiveness goal on the shipped energy models against all 240 takes they learned
// from (docs/EVALUATION.md, Motion): at strengths 0 and 1 every joint group's mean speed,
// the duration and the hand cycles within 15 % of the class means, each monotone from 0
// to 1. Needs the data and the shipped models.
TEST(ShippedModels, EnergySynthesisMeetsTheExpressivenessGoal) {
  EMOTUNE_REQUIRE_SHARED_DATA("mocap/bandai2-energy");
  const fs::path dir = emotune::test::shipped("motion");
  if (!fs::exists(dir / "energy_walk.yml")) GTEST_SKIP() << "SKIPPED: " << dir << " holds no shipped models";
  std::vector<LoadFailure> failures;
  const auto takes =
      load_takes({(emotune::test::shared_data_dir() / "mocap/bandai2-energy").string()}, 0, &failures);
  ASSERT_EQ(takes.size(), 240u);
  int models = 0;
  for (const char* action : {"raise-up-both-hands", "run", "walk", "wave-both-hands"}) {
    const MotionModel model = load_motion_model((dir / (std::string("energy_") + action + ".yml")).string());
    ASSERT_FALSE(model.exemplars.empty()) << action;
    const Expressiveness e = expressiveness(model, takes, *find_emotion_scale("energy"));
    ++models;
    for (int q = 0; q < kExpressivenessQuantities; ++q) {
      for (const ExpressivenessAt& at : e.at)
        EXPECT_TRUE(at.within_goal(q)) << action << " " << expressiveness_quantity_name(q) << " at " << at.strength
                                       << ": " << at.ratio(q) << " of the class mean";
      EXPECT_TRUE(e.monotone[q]) << action << " " << expressiveness_quantity_name(q) << " not monotone";
    }
  }
  EXPECT_EQ(models, 4);
}
