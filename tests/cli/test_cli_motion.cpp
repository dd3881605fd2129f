// The motion subcommands of the built `emotune` binary: exit codes, messages, outputs.
#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <memory>
#include <set>
#include <string>
#include <unistd.h>

#include <nlohmann/json.hpp>

#include "../motion/real_format_bvh.h"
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
  // Beyond the outermost exemplars (the normal and active classes' mean strengths, 0 and
  // 1) the output says what is held.
  const std::string far = (root / "walk_far.bvh").string();
  CliRun beyond = run_emotune("synth --action walk --emotion energy --strength 1.5 -o " + far + models);
  ASSERT_EQ(beyond.exit_code, 0) << beyond.output;
  EXPECT_NE(beyond.output.find("beyond the exemplars' strengths"), std::string::npos) << beyond.output;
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
  if (!fs::exists(emotune::test::shipped("motion/energy_walk.yml")))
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
  ASSERT_EQ(r["emotions"]["energy"]["expressiveness"].size(), 1u);
  const auto& expressive = r["emotions"]["energy"]["expressiveness"][0];
  ASSERT_EQ(expressive["at"].size(), 2u);
  for (const char* quantity : {"hands", "feet", "head", "root", "duration", "hand cycles"})
    EXPECT_GT(expressive["at"][1][quantity]["class_mean"].get<double>(), 0.0) << quantity;
  ASSERT_EQ(r["models"].size(), 1u);
  EXPECT_TRUE(r["models"][0]["finite"].get<bool>());
}

// train-motion measures each model it writes on held-out takes of its action and warns
// exactly when the ±15 % expressiveness goal is missed, naming what misses it.
TEST(CliMotion, TrainMotionWarnsWhenHeldOutExpressivenessMissesTheGoal) {
  const fs::path out = models_dir() / "models_again";
  CliRun train = run_emotune("train-motion --json --data " + (models_dir() / "data").string() + " -o " + out.string(),
                             emotune::test::CliStderr::ToTestLog);
  ASSERT_EQ(train.exit_code, 0) << train.output;
  const auto r = nlohmann::json::parse(train.output);
  ASSERT_EQ(r["models"].size(), 1u);
  const auto& model = r["models"][0];
  ASSERT_TRUE(model.contains("heldout_expressiveness")) << train.output;
  const auto& heldout = model["heldout_expressiveness"];
  bool misses = false;
  for (const auto& at : heldout["at"])
    for (const char* quantity : {"hands", "feet", "head", "root", "duration", "hand cycles"}) {
      EXPECT_GT(at[quantity]["class_mean"].get<double>(), 0.0) << quantity;
      misses = misses || !at[quantity]["within_goal"].get<bool>();
    }
  for (const auto& [quantity, monotone] : heldout["monotone"].items()) misses = misses || !monotone.get<bool>();
  EXPECT_EQ(heldout["meets_goal"].get<bool>(), !misses);
  const bool warned = r.contains("warnings") && !r["warnings"].empty();
  EXPECT_EQ(warned, misses) << train.output;
  if (warned) {
    EXPECT_NE(r["warnings"][0].get<std::string>().find("energy walk"), std::string::npos);
  }
}

TEST(CliMotion, EvalMotionMeasuresGivenModelsAgainstTheFoldersClassMeans) {
  const std::string data = (models_dir() / "data").string(), models = (models_dir() / "models").string();
  CliRun eval = run_emotune("eval-motion --data " + data + " --models " + models + " --expressiveness-only --json");
  ASSERT_EQ(eval.exit_code, 0) << eval.output;
  const auto r = nlohmann::json::parse(eval.output);
  ASSERT_EQ(r["expressiveness_of_models"].size(), 1u);
  const auto& row = r["expressiveness_of_models"][0];
  EXPECT_EQ(row["action"], "walk");
  // The synthesis at 0 against the 4 normal takes, at 1 against the 4 active ones.
  for (int k = 0; k < 2; ++k) {
    EXPECT_EQ(row["at"][k]["class_takes"].get<int>(), 4);
    const double ratio = row["at"][k]["hands"]["ratio"].get<double>();
    EXPECT_GT(ratio, 0.0);
    EXPECT_EQ(row["at"][k]["hands"]["within_goal"].get<bool>(), std::abs(ratio - 1) <= 0.15);
  }
  CliRun text = run_emotune("eval-motion --data " + data + " --models " + models + " --expressiveness-only");
  ASSERT_EQ(text.exit_code, 0) << text.output;
  EXPECT_NE(text.output.find("Expressiveness"), std::string::npos) << text.output;
  EXPECT_NE(text.output.find("hand cycles"), std::string::npos) << text.output;
}

namespace {

// A folder for one test, emptied first.
fs::path scratch_dir(const std::string& name) {
  const fs::path dir = fs::temp_directory_path() / ("emotune_cli_real_" + name + "_" + std::to_string(::getpid()));
  fs::remove_all(dir);
  fs::create_directories(dir);
  return dir;
}

void write_text(const fs::path& path, const std::string& text) { std::ofstream(path) << text; }

}  // namespace

TEST(CliMotion, StatsSaysWhichUnitAndUpAxisAndLeavesTheReferencePoseOut) {
  const fs::path dir = scratch_dir("stats");
  emotune::test::BvhStyle style;
  style.metres_per_unit = 0.0254 / 0.45;
  style.t_pose_first = true;
  const std::string file = (dir / "01_01.bvh").string();
  emotune::motion::write_bvh(file, emotune::test::real_format_walk(emotune::test::cmu_like_joints(), 61, style));
  CliRun text = run_emotune("motion-stats " + file);
  ASSERT_EQ(text.exit_code, 0) << text.output;
  EXPECT_NE(text.output.find("unit: leg (thigh + shin of 'LeftFoot') is 14.89 units: 0.84 m in ASF units"),
            std::string::npos) << text.output;
  EXPECT_NE(text.output.find("up axis: +Y"), std::string::npos) << text.output;
  EXPECT_NE(text.output.find("frame 1 is a reference pose"), std::string::npos) << text.output;
  const auto s = nlohmann::json::parse(run_emotune("motion-stats --json " + file).output);
  EXPECT_EQ(s["unit"], "asf");
  EXPECT_EQ(s["frames"], 60);
  EXPECT_TRUE(s["reference_pose_left_out"].get<bool>());
  // The wrist at a walker's speed in metres per second.
  EXPECT_GT(s["joints"][20]["mean_speed"].get<double>(), 0.8) << s["joints"][20]["name"];
  const auto kept = nlohmann::json::parse(run_emotune("motion-stats --json --keep-first-frame --units cm --up z " + file).output);
  EXPECT_EQ(kept["frames"], 61);
  EXPECT_EQ(kept["metres_per_unit"], 0.01);
  EXPECT_EQ(kept["up_axis"], "+Z");
  EXPECT_EQ(run_emotune("motion-stats --units furlong " + file).exit_code, 2);
  EXPECT_EQ(run_emotune("motion-stats --up w " + file).exit_code, 2);
  fs::remove_all(dir);
}

TEST(CliMotion, HostileFilesAreAnsweredNotCrashedOn) {
  const fs::path dir = scratch_dir("hostile");
  write_text(dir / "deep.bvh", emotune::test::deep_chain_bvh(20000));
  CliRun deep = run_emotune("motion-stats --json " + (dir / "deep.bvh").string());
  EXPECT_EQ(deep.exit_code, 0) << deep.output.substr(0, 400);
  const std::string header = "HIERARCHY\nROOT a\n{\nOFFSET 0 0 0\nCHANNELS 3 Xposition Yposition Zposition\n}\nMOTION\n";
  write_text(dir / "huge.bvh", header + "Frames: 1000000000\nFrame Time: 0.1\n1 2 3\n");
  write_text(dir / "wrap.bvh", header + "Frames: 3000000000\nFrame Time: 0.1\n1 2 3\n");
  for (const auto& [name, message] : {std::pair<std::string, std::string>{"huge.bvh", "1 of 1000000000 frames"},
                                      {"wrap.bvh", "Frames: 3000000000 is more than"}}) {
    CliRun r = run_emotune("motion-stats " + (dir / name).string());
    EXPECT_EQ(r.exit_code, 1) << r.output;
    EXPECT_NE(r.output.find(message), std::string::npos) << r.output;
    EXPECT_EQ(r.output.find("bad_alloc"), std::string::npos) << r.output;
    EXPECT_EQ(r.output.find("-2147483648"), std::string::npos) << r.output;
  }
  write_text(dir / "big.bvh", header + "Frames: 2\nFrame Time: 0.1\n1e300 0 0\n-1e300 0 0\n");
  const auto big = nlohmann::json::parse(run_emotune("motion-stats --json " + (dir / "big.bvh").string()).output);
  EXPECT_FALSE(big["finite"].get<bool>());
  EXPECT_TRUE(big["joints"][0]["mean_speed"].is_null());
  // Training on the deep hierarchy: no model (no labels to learn from), no crash.
  fs::create_directories(dir / "data");
  fs::copy_file(dir / "deep.bvh", dir / "data" / "dataset-1_walk_normal_001.bvh");
  CliRun train = run_emotune("train-motion --data " + (dir / "data").string() + " -o " + (dir / "models").string());
  EXPECT_EQ(train.exit_code, 1) << train.output.substr(0, 400);
  EXPECT_NE(train.output.find("no action has takes of a neutral style"), std::string::npos) << train.output.substr(0, 400);
  fs::remove_all(dir);
}

TEST(CliMotion, TrainsOnCmuLikeTakesLabelledByACsvAndSynthesizesOnTheirSkeleton) {
  const fs::path dir = scratch_dir("cmu");
  fs::create_directories(dir / "takes");
  std::string csv = "file,action,emotion,strength\n";
  for (int level = 0; level < 3; ++level)
    for (int i = 0; i < 4; ++i) {
      emotune::test::BvhStyle style;
      style.metres_per_unit = 0.0254 / 0.45;
      style.t_pose_first = true;
      style.speed = 0.7 + 0.35 * level + 0.03 * i;
      style.amplitude = 0.6 + 0.4 * level;
      style.phase = 0.7 * i;
      const std::string name = "subject" + std::to_string(level) + "_" + std::to_string(i) + ".bvh";
      emotune::motion::write_bvh((dir / "takes" / name).string(),
                                 emotune::test::real_format_walk(emotune::test::cmu_like_joints(), 61 + 5 * i, style));
      csv += name + ",stroll,energy," + std::to_string(level - 1) + "\n";
    }
  write_text(dir / "takes.csv", csv);
  const std::string models = (dir / "models").string();
  CliRun unlabelled = run_emotune("train-motion --data " + (dir / "takes").string() + " -o " + models);
  EXPECT_EQ(unlabelled.exit_code, 1);
  EXPECT_NE(unlabelled.output.find("file name follows neither"), std::string::npos) << unlabelled.output;
  CliRun train = run_emotune("train-motion --data " + (dir / "takes").string() + " --labels " + (dir / "takes.csv").string() +
                             " -o " + models);
  ASSERT_EQ(train.exit_code, 0) << train.output;
  EXPECT_NE(train.output.find("Units: ASF units"), std::string::npos) << train.output;
  EXPECT_NE(train.output.find("reference pose (frame 1) of 12 of 12 takes"), std::string::npos) << train.output;
  EXPECT_NE(train.output.find("1 of 1 models trained"), std::string::npos) << train.output;
  EXPECT_EQ(train.output.find("of 0 actions"), std::string::npos) << train.output;
  const std::string out = (dir / "stroll.bvh").string();
  CliRun synth = run_emotune("synth --models " + models + " --action stroll --emotion energy --strength 1 -o " + out + " --json");
  ASSERT_EQ(synth.exit_code, 0) << synth.output;
  const auto result = nlohmann::json::parse(synth.output);
  EXPECT_GT(result["mean_wrist_speed"].get<double>(), 0.5) << synth.output;  // metres per second
  const emotune::motion::Motion m = emotune::motion::load_motion(out);
  EXPECT_EQ(m.skeleton.joint_count(), 31);
  EXPECT_EQ(m.skeleton.joints[1].name, "LHipJoint");
  EXPECT_TRUE(m.positions.allFinite());

  CliRun eval = run_emotune("eval-motion --repeats 1 --data " + (dir / "takes").string() + " --labels " +
                            (dir / "takes.csv").string() + " --json");
  EXPECT_EQ(eval.exit_code, 0) << eval.output.substr(0, 400);
  fs::remove_all(dir);
}

TEST(CliMotion, EvalMotionOnAFolderItCannotEvaluateSaysWhy) {
  const fs::path dir = scratch_dir("neutral_only");
  for (int i = 0; i < 3; ++i)
    emotune::motion::write_bvh((dir / ("dataset-9_walk_normal_00" + std::to_string(i) + ".bvh")).string(),
                               emotune::test::synthetic_walk(1, i, 40));
  CliRun eval = run_emotune("eval-motion --data " + dir.string());
  EXPECT_EQ(eval.exit_code, 1) << eval.output;
  EXPECT_NE(eval.output.find("nothing to evaluate: no action has takes of a neutral style"), std::string::npos)
      << eval.output;
  EXPECT_NE(eval.output.find("walk: normal 3"), std::string::npos) << eval.output;
  fs::remove_all(dir);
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

// train-motion on a folder that is not the shipped set: bandai2-energy without one action
// (the walk, whose 8 s takes cost the most to train; about 20 s on 2 cores). Every model
// it writes must meet the ±15 % expressiveness goal on its own held-out takes (the half
// it did not learn from, as train-motion measures and warns), each quantity monotone
// from 0 to 1. With --synthesis keyframes raise-up, run and wave all miss it.
TEST(CliMotionFullData, TrainMotionLeavingOneActionOutMeetsTheExpressivenessGoal) {
  EMOTUNE_REQUIRE_SHARED_DATA("mocap/bandai2-energy");
  const fs::path dir = scratch_dir("leave_one_action_out");
  fs::create_directories(dir / "data");
  int linked = 0;
  for (const auto& entry : fs::directory_iterator(emotune::test::shared_data_dir() / "mocap/bandai2-energy")) {
    const std::string name = entry.path().filename().string();
    if (entry.path().extension() != ".bvh" || name.find("_walk_") != std::string::npos) continue;
    fs::create_symlink(fs::absolute(entry.path()), dir / "data" / name);  // the data stay as they are
    ++linked;
  }
  ASSERT_EQ(linked, 180);
  const CliRun train =
      run_emotune("train-motion --json --data " + emotune::test::quoted(dir / "data") + " -o " +
                      emotune::test::quoted(dir / "models"),
                  emotune::test::CliStderr::ToTestLog);
  ASSERT_EQ(train.exit_code, 0) << train.output.substr(0, 2000);
  const auto r = nlohmann::json::parse(train.output);
  ASSERT_EQ(r["models"].size(), 3u);
  std::set<std::string> actions;
  for (const auto& model : r["models"]) {
    const std::string action = model["action"].get<std::string>();
    actions.insert(action);
    EXPECT_TRUE(fs::exists(model["file"].get<std::string>())) << action;
    ASSERT_TRUE(model.contains("heldout_expressiveness")) << action << ": no held-out measurement";
    const auto& heldout = model["heldout_expressiveness"];
    ASSERT_EQ(heldout["at"].size(), 2u) << action;
    for (const auto& at : heldout["at"])
      for (const char* quantity : {"hands", "feet", "head", "root", "duration", "hand cycles"})
        EXPECT_TRUE(at[quantity]["within_goal"].get<bool>())
            << action << " " << quantity << " at " << at["strength"] << ": " << at[quantity]["ratio"]
            << " of the held-out class mean";
    for (const auto& [quantity, monotone] : heldout["monotone"].items())
      EXPECT_TRUE(monotone.get<bool>()) << action << " " << quantity << " not monotone";
  }
  EXPECT_EQ(actions, (std::set<std::string>{"raise-up-both-hands", "run", "wave-both-hands"}));
  EXPECT_FALSE(r.contains("warnings") && !r["warnings"].empty()) << r["warnings"].dump();
  fs::remove_all(dir);
}
