// The motion subcommands of the built `emotune` binary: exit codes, messages, outputs.
#include <gtest/gtest.h>

#include <array>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <memory>
#include <string>
#include <unistd.h>

#include <nlohmann/json.hpp>

#include "../motion/synthetic_motion.h"
#include "../test_support.h"
#include "cli_runner.h"
#include "emotune/motion/motion.h"

namespace fs = std::filesystem;

namespace {

using emotune::test::CliRun;
using emotune::test::run_emotune;

// A small training folder of synthetic takes and the models trained on it (once).
const fs::path& models_dir() {
  static const fs::path dir = [] {
    // One folder per test process: ctest -j runs this file's tests side by side.
    const fs::path root = fs::temp_directory_path() / ("emotune_cli_motion_" + std::to_string(::getpid()));
    fs::remove_all(root);
    fs::create_directories(root / "data");
    const char* styles[] = {"exhausted", "normal", "active"};
    for (int level = 0; level < 3; ++level)
      for (int i = 0; i < 4; ++i)
        emotune::motion::write_bvh(
            (root / "data" / ("dataset-9_walk_" + std::string(styles[level]) + "_00" + std::to_string(i) + ".bvh")).string(),
            emotune::test::synthetic_walk(level, 10 * level + i, 60 + 4 * i));
    const CliRun r = run_emotune("train-motion --data " + (root / "data").string() + " -o " + (root / "models").string());
    EXPECT_EQ(r.exit_code, 0) << r.output;
    return root;
  }();
  return dir;
}

}  // namespace

TEST(CliMotion, TrainListSynthesizeAndStats) {
  const fs::path root = models_dir();
  ASSERT_TRUE(fs::exists(root / "models" / "energy_walk.yml"));
  const std::string models = " --models " + (root / "models").string();
  CliRun list = run_emotune("synth --list --json" + models);
  ASSERT_EQ(list.exit_code, 0) << list.output;
  const auto listed = nlohmann::json::parse(list.output);
  ASSERT_EQ(listed["models"].size(), 1u);
  EXPECT_EQ(listed["models"][0]["action"], "walk");
  EXPECT_EQ(listed["models"][0]["emotion"], "energy");

  const std::string bvh = (root / "walk.bvh").string(), csv = (root / "walk.csv").string();
  CliRun synth = run_emotune("synth --action walk --emotion energy --strength 0.8 -o " + bvh + " --json" + models);
  ASSERT_EQ(synth.exit_code, 0) << synth.output;
  const auto result = nlohmann::json::parse(synth.output);
  EXPECT_GT(result["frames"].get<int>(), 10);
  EXPECT_EQ(result["frame_rate"].get<double>(), 30.0);
  const emotune::motion::Motion m = emotune::motion::load_motion(bvh);
  EXPECT_EQ(m.frame_count(), result["frames"].get<int>());
  EXPECT_EQ(m.skeleton.joint_count(), 11);
  EXPECT_FALSE(result.contains("beyond_training")) << synth.output;
  EXPECT_TRUE(result.contains("detail_donor_strength")) << synth.output;  // a number, or null without detail
  // Beyond the training strengths the output says what is held.
  const std::string far = (root / "walk_far.bvh").string();
  CliRun beyond = run_emotune("synth --action walk --emotion energy --strength 1.5 -o " + far + models);
  ASSERT_EQ(beyond.exit_code, 0) << beyond.output;
  EXPECT_NE(beyond.output.find("beyond the training strengths"), std::string::npos) << beyond.output;
  EXPECT_EQ(run_emotune("synth --action walk --emotion energy --strength 0.8 -o " + csv + models).exit_code, 0);
  EXPECT_TRUE(fs::exists(csv));
  // An existing output is kept unless --overwrite.
  CliRun again = run_emotune("synth --action walk --emotion energy --strength 0.8 -o " + csv + models);
  EXPECT_EQ(again.exit_code, 1);
  EXPECT_NE(again.output.find("exists"), std::string::npos) << again.output;

  CliRun stats = run_emotune("motion-stats " + bvh + " --json");
  ASSERT_EQ(stats.exit_code, 0) << stats.output;
  const auto s = nlohmann::json::parse(stats.output);
  EXPECT_EQ(s["joints"].size(), 11u);
  EXPECT_TRUE(s["finite"].get<bool>());
  EXPECT_NEAR(s["joints"][4]["bone_length"].get<double>(), 0.5, 0.005);  // Hand_L: 50 cm forearm
}

TEST(CliMotion, RefusesBadStrengthUnknownModelAndBadFiles) {
  const std::string models = " --models " + (models_dir() / "models").string();
  const std::string out = (models_dir() / "x.bvh").string();
  CliRun high = run_emotune("synth --action walk --emotion energy --strength 1.6 -o " + out + models);
  EXPECT_EQ(high.exit_code, 2);
  EXPECT_NE(high.output.find("outside [-0.5, 1.5]"), std::string::npos) << high.output;
  CliRun anger = run_emotune("synth --action walk --emotion anger --strength 0.5 -o " + out + models);
  EXPECT_EQ(anger.exit_code, 1);
  EXPECT_NE(anger.output.find("available: walk/energy"), std::string::npos) << anger.output;
  EXPECT_EQ(run_emotune("synth --action walk --emotion sadness --strength 0.5 -o " + out + models).exit_code, 2);
  EXPECT_FALSE(fs::exists(out));
  CliRun bad = run_emotune("motion-stats " + emotune::test::fixture("motion/nan_value.bvh").string() + " " +
                emotune::test::fixture("motion/walk_cut.bvh").string());
  EXPECT_EQ(bad.exit_code, 1);
  EXPECT_NE(bad.output.find("nan_value.bvh:137"), std::string::npos) << bad.output;
  EXPECT_NE(bad.output.find("walk_cut.bvh: 21 frames"), std::string::npos) << bad.output;
}

TEST(CliMotion, ShippedModelsAreFoundAndListed) {
  CliRun list = run_emotune("synth --list");
  if (!fs::exists(fs::path(EMOTUNE_SOURCE_DIR) / "resources/motion/energy_walk.yml"))
    GTEST_SKIP() << "SKIPPED: resources/motion holds no shipped models";
  ASSERT_EQ(list.exit_code, 0) << list.output;
  EXPECT_NE(list.output.find("wave-both-hands"), std::string::npos) << list.output;
  EXPECT_NE(list.output.find("anger, happiness"), std::string::npos) << list.output;
}

TEST(CliMotion, EvalMotionReportsEveryFigure) {
  CliRun eval = run_emotune("eval-motion --data " + (models_dir() / "data").string() + " --repeats 1 --json");
  ASSERT_EQ(eval.exit_code, 0) << eval.output;
  const auto r = nlohmann::json::parse(eval.output);
  EXPECT_GT(r["keyframe_error_cm"].get<double>(), 0.0);
  ASSERT_TRUE(r["emotions"].contains("energy"));
  EXPECT_FALSE(r["emotions"]["energy"]["heldout"].empty());
  EXPECT_FALSE(r["emotions"]["energy"]["synthesis_error_cm"].empty());
  ASSERT_EQ(r["models"].size(), 1u);
  EXPECT_TRUE(r["models"][0]["finite"].get<bool>());
}

// synth reads the one model asked for: a folder with a file that is no model and a model
// cut short still synthesizes the others; --list names the unreadable file and exits 1;
// asking for the cut model names its file.
TEST(CliMotion, SynthReadsOnlyTheModelAskedFor) {
  const fs::path root = models_dir();
  const fs::path folder = root / "with_bad_files";
  fs::remove_all(folder);
  fs::create_directories(folder);
  fs::copy_file(root / "models" / "energy_walk.yml", folder / "energy_walk.yml");
  std::ofstream(folder / "anger_bow.yml") << "not a model\n";
  {
    std::ifstream in(root / "models" / "energy_walk.yml");
    std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    text = text.substr(0, text.size() / 2);
    text.replace(text.find("action: walk"), 12, "action: limp");
    std::ofstream(folder / "energy_limp.yml") << text;
  }
  const std::string models = " --models " + folder.string();
  const std::string bvh = (folder / "walk.bvh").string();
  const CliRun synth = run_emotune("synth --action walk --emotion energy --strength 0.5 -o " + bvh + models);
  EXPECT_EQ(synth.exit_code, 0) << synth.output;
  EXPECT_TRUE(fs::exists(bvh));
  const CliRun list = run_emotune("synth --list" + models);
  EXPECT_EQ(list.exit_code, 1) << list.output;
  EXPECT_NE(list.output.find("anger_bow.yml"), std::string::npos) << list.output;
  EXPECT_NE(list.output.find("limp"), std::string::npos) << list.output;
  EXPECT_NE(list.output.find("walk"), std::string::npos) << list.output;
  const CliRun cut = run_emotune("synth --action limp --emotion energy --strength 0.5 -o " +
                                 (folder / "limp.bvh").string() + models);
  EXPECT_EQ(cut.exit_code, 1) << cut.output;
  EXPECT_NE(cut.output.find("energy_limp.yml"), std::string::npos) << cut.output;
  EXPECT_FALSE(fs::exists(folder / "limp.bvh"));
  fs::remove_all(folder);
}
