// The motion subcommands of the built `emotune` binary: exit codes, messages, outputs.
#include <gtest/gtest.h>

#include <array>
#include <cstdio>
#include <filesystem>
#include <memory>
#include <string>

#include <nlohmann/json.hpp>

#include "../motion/synthetic_motion.h"
#include "../test_support.h"
#include "emotune/motion/motion.h"

namespace fs = std::filesystem;

namespace {

struct CommandRun {
  int code = -1;
  std::string out;  // stdout and stderr together
};

CommandRun run(const std::string& args) {
  const std::string command = std::string(EMOTUNE_BINARY_DIR) + "/cli/emotune " + args + " 2>&1";
  CommandRun r;
  std::unique_ptr<FILE, int (*)(FILE*)> pipe(popen(command.c_str(), "r"), pclose);
  std::array<char, 4096> buffer;
  while (fgets(buffer.data(), buffer.size(), pipe.get())) r.out += buffer.data();
  const int status = pclose(pipe.release());
  r.code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  return r;
}

// A small training folder of synthetic takes and the models trained on it (once).
const fs::path& models_dir() {
  static const fs::path dir = [] {
    const fs::path root = fs::temp_directory_path() / "emotune_cli_motion";
    fs::remove_all(root);
    fs::create_directories(root / "data");
    const char* styles[] = {"exhausted", "normal", "active"};
    for (int level = 0; level < 3; ++level)
      for (int i = 0; i < 4; ++i)
        emotune::motion::write_bvh(
            (root / "data" / ("dataset-9_walk_" + std::string(styles[level]) + "_00" + std::to_string(i) + ".bvh")).string(),
            emotune::test::synthetic_walk(level, 10 * level + i, 60 + 4 * i));
    const CommandRun r = run("train-motion --data " + (root / "data").string() + " -o " + (root / "models").string());
    EXPECT_EQ(r.code, 0) << r.out;
    return root;
  }();
  return dir;
}

}  // namespace

TEST(CliMotion, TrainListSynthesizeAndStats) {
  const fs::path root = models_dir();
  ASSERT_TRUE(fs::exists(root / "models" / "energy_walk.yml"));
  const std::string models = " --models " + (root / "models").string();
  CommandRun list = run("synth --list --json" + models);
  ASSERT_EQ(list.code, 0) << list.out;
  const auto listed = nlohmann::json::parse(list.out);
  ASSERT_EQ(listed["models"].size(), 1u);
  EXPECT_EQ(listed["models"][0]["action"], "walk");
  EXPECT_EQ(listed["models"][0]["emotion"], "energy");

  const std::string bvh = (root / "walk.bvh").string(), csv = (root / "walk.csv").string();
  CommandRun synth = run("synth --action walk --emotion energy --strength 0.8 -o " + bvh + " --json" + models);
  ASSERT_EQ(synth.code, 0) << synth.out;
  const auto result = nlohmann::json::parse(synth.out);
  EXPECT_GT(result["frames"].get<int>(), 10);
  EXPECT_EQ(result["frame_rate"].get<double>(), 30.0);
  const emotune::motion::Motion m = emotune::motion::load_motion(bvh);
  EXPECT_EQ(m.frame_count(), result["frames"].get<int>());
  EXPECT_EQ(m.skeleton.joint_count(), 11);
  EXPECT_EQ(run("synth --action walk --emotion energy --strength 0.8 -o " + csv + models).code, 0);
  EXPECT_TRUE(fs::exists(csv));
  // An existing output is kept unless --overwrite.
  CommandRun again = run("synth --action walk --emotion energy --strength 0.8 -o " + csv + models);
  EXPECT_EQ(again.code, 1);
  EXPECT_NE(again.out.find("exists"), std::string::npos) << again.out;

  CommandRun stats = run("motion-stats " + bvh + " --json");
  ASSERT_EQ(stats.code, 0) << stats.out;
  const auto s = nlohmann::json::parse(stats.out);
  EXPECT_EQ(s["joints"].size(), 11u);
  EXPECT_TRUE(s["finite"].get<bool>());
  EXPECT_NEAR(s["joints"][4]["bone_length"].get<double>(), 0.5, 0.005);  // Hand_L: 50 cm forearm
}

TEST(CliMotion, RefusesBadStrengthUnknownModelAndBadFiles) {
  const std::string models = " --models " + (models_dir() / "models").string();
  const std::string out = (models_dir() / "x.bvh").string();
  CommandRun high = run("synth --action walk --emotion energy --strength 1.6 -o " + out + models);
  EXPECT_EQ(high.code, 2);
  EXPECT_NE(high.out.find("outside [-0.5, 1.5]"), std::string::npos) << high.out;
  CommandRun anger = run("synth --action walk --emotion anger --strength 0.5 -o " + out + models);
  EXPECT_EQ(anger.code, 1);
  EXPECT_NE(anger.out.find("available: walk/energy"), std::string::npos) << anger.out;
  EXPECT_EQ(run("synth --action walk --emotion sadness --strength 0.5 -o " + out + models).code, 2);
  EXPECT_FALSE(fs::exists(out));
  CommandRun bad = run("motion-stats " + emotune::test::fixture("motion/nan_value.bvh").string() + " " +
                emotune::test::fixture("motion/walk_cut.bvh").string());
  EXPECT_EQ(bad.code, 1);
  EXPECT_NE(bad.out.find("nan_value.bvh:137"), std::string::npos) << bad.out;
  EXPECT_NE(bad.out.find("walk_cut.bvh: 21 frames"), std::string::npos) << bad.out;
}

TEST(CliMotion, ShippedModelsAreFoundAndListed) {
  CommandRun list = run("synth --list");
  if (!fs::exists(fs::path(EMOTUNE_SOURCE_DIR) / "resources/motion/energy_walk.yml"))
    GTEST_SKIP() << "SKIPPED: resources/motion holds no shipped models";
  ASSERT_EQ(list.code, 0) << list.out;
  EXPECT_NE(list.out.find("wave-both-hands"), std::string::npos) << list.out;
  EXPECT_NE(list.out.find("anger, happiness"), std::string::npos) << list.out;
}

TEST(CliMotion, EvalMotionReportsEveryFigure) {
  CommandRun eval = run("eval-motion --data " + (models_dir() / "data").string() + " --repeats 1 --json");
  ASSERT_EQ(eval.code, 0) << eval.out;
  const auto r = nlohmann::json::parse(eval.out);
  EXPECT_GT(r["keyframe_error_cm"].get<double>(), 0.0);
  ASSERT_TRUE(r["emotions"].contains("energy"));
  EXPECT_FALSE(r["emotions"]["energy"]["heldout"].empty());
  EXPECT_FALSE(r["emotions"]["energy"]["synthesis_error_cm"].empty());
  ASSERT_EQ(r["models"].size(), 1u);
  EXPECT_TRUE(r["models"][0]["finite"].get<bool>());
}
