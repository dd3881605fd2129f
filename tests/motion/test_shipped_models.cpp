// Every shipped model (resources/motion, committed) at every strength in [-0.5, 1.5]:
// no joint faster than 1.2 x the fastest joint of its training takes, no NaN, bones kept;
// each has its tempo, every energy model's wrists speed up with strength (rho >= 0.9), and
// no foot goes below the floor of its training takes.
#include <gtest/gtest.h>

#include <filesystem>

#include "emotune/motion/floor_contact.h"
#include "emotune/motion/motion_evaluation.h"
#include "emotune/motion/motion_model.h"

using namespace emotune::motion;
namespace fs = std::filesystem;

TEST(ShippedModels, SynthesisStaysWithinTheTrainingSpeed) {
  const fs::path dir = fs::path(EMOTUNE_SOURCE_DIR) / "resources" / "motion";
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
    EXPECT_EQ(model.tempo.output_dimension(), 1) << entry.path() << ": no tempo (a version-1 file: retrain)";
    ASSERT_TRUE(model.feet_above_floor) << entry.path() << ": no floor (a version-4 file: retrain)";
    for (double s : {-0.5, 0.0, 0.5, 1.0, 1.5}) {
      const Motion m = model.synthesize(s);
      EXPECT_GE(lowest_foot_height(m.positions * m.metres_per_unit, find_legs(m.skeleton)), model.floor_height - 1e-9)
          << entry.path() << " at strength " << s;
    }
    if (model.emotion == "energy") {
      EXPECT_GE(r.rho_wrist_speed, 0.9) << entry.path();
    }
  }
  if (models == 0) GTEST_SKIP() << "SKIPPED: " << dir << " holds no shipped models";
  EXPECT_EQ(models, 24);
}
