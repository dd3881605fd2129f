// What the `emotune` commands never do to users' files, as a user runs them: no output
// through a link's target onto an original, no report over a photo, checks before the
// work, pipes refused at once, numeric options checked before any model loads, long
// names, and two batches sharing one output folder.
#include <gtest/gtest.h>
#include <sys/stat.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <future>
#include <iterator>

#include <nlohmann/json.hpp>

#include "../face/face_edit_support.h"
#include "cli_runner.h"
#include "emotune/face/face_model.h"

namespace fs = std::filesystem;

namespace {

using emotune::test::bytes_of;
using emotune::test::CliRun;
using emotune::test::quoted;
using emotune::test::run_emotune;

bool contains(const std::string& text, const std::string& part) { return text.find(part) != std::string::npos; }

// A scratch folder; `model` is a small face model so edits need no shipped data.
class UsersFiles : public ::testing::Test {
 protected:
  void SetUp() override {
    dir = fs::temp_directory_path() / ("emotune_cli_users_files_" + std::to_string(::getpid()));
    fs::remove_all(dir);
    fs::create_directories(dir);
    sample = emotune::test::shipped("samples/astronaut.png");
  }
  void TearDown() override { fs::remove_all(dir); }
  void need_editing() {
    if (emotune::test::landmark_model().empty())
      GTEST_SKIP() << "SKIPPED: needs the dlib 68-point landmark model (Debian package libdlib-data)";
    model = dir / "smile.yml";
    emotune::save_face_model(model.string(), emotune::test::synthetic_smile_model());
  }
  std::string with_model() const { return " --model " + quoted(model); }
  fs::path dir, model, sample;
};

}  // namespace

TEST_F(UsersFiles, ALinkedInputNeverLeadsAnOutputOntoItsTarget) {
  need_editing();
  if (IsSkipped()) return;
  fs::create_directories(dir / "src");
  fs::create_directories(dir / "in");
  fs::copy_file(sample, dir / "src" / "a.png");
  fs::create_symlink(dir / "src" / "a.png", dir / "in" / "a.png");
  const std::string original = bytes_of(dir / "src" / "a.png");
  const CliRun run = run_emotune("batch " + quoted(dir / "in") + " " + quoted(dir / "out") +
                                 " --happiness 1 --overwrite --report " + quoted(dir / "report.json") + with_model());
  EXPECT_EQ(run.exit_code, 0) << run.output;
  EXPECT_EQ(bytes_of(dir / "src" / "a.png"), original);
  EXPECT_TRUE(fs::is_regular_file(dir / "out" / "a.png"));
  const nlohmann::json report = nlohmann::json::parse(bytes_of(dir / "report.json"));
  EXPECT_EQ(report["files"][0]["output"], (dir / "out" / "a.png").string());
}

TEST_F(UsersFiles, AReportNeverReplacesAPhotoAndIsCheckedBeforeTheWork) {
  need_editing();
  if (IsSkipped()) return;
  fs::create_directories(dir / "brep");
  fs::copy_file(sample, dir / "brep" / "photo.png");
  const std::string original = bytes_of(dir / "brep" / "photo.png");
  const std::string batch = "batch " + quoted(dir / "brep") + " " + quoted(dir / "out") + with_model();
  struct Case {
    fs::path report;
    std::string flags, says;
  };
  std::ofstream(dir / "old.json") << "{}";
  const Case cases[] = {
      {dir / "brep" / "photo.png", "", "never replaced"},              // an input photo
      {dir / "brep" / "photo.png", " --overwrite", "never replaced"},  // not even with --overwrite
      {dir / "out" / "photo.png", " --overwrite", "never replaced"},   // nor an output of the batch
      {dir / "missing" / "report.json", "", "does not exist"},        // a missing folder: up front
      {dir / "old.json", "", "already exists"},                       // an existing file
  };
  for (const Case& c : cases) {
    const CliRun run = run_emotune(batch + c.flags + " --report " + quoted(c.report));
    EXPECT_EQ(run.exit_code, 2) << c.report << c.flags << "\n" << run.output;
    EXPECT_TRUE(contains(run.output, "--report")) << run.output;
    EXPECT_TRUE(contains(run.output, c.says)) << run.output;
    EXPECT_FALSE(fs::exists(dir / "out")) << "the batch ran before its report was checked";
  }
  EXPECT_EQ(bytes_of(dir / "brep" / "photo.png"), original);
  EXPECT_EQ(bytes_of(dir / "old.json"), "{}");
  const CliRun replaced = run_emotune(batch + " --overwrite --report " + quoted(dir / "old.json"));
  EXPECT_EQ(replaced.exit_code, 0) << replaced.output;
  EXPECT_EQ(nlohmann::json::parse(bytes_of(dir / "old.json"))["done"], 1);
}

TEST_F(UsersFiles, APipeOrAFolderGivenAsAPhotoIsRefusedAtOnce) {
  ASSERT_EQ(::mkfifo((dir / "fifo.jpg").c_str(), 0600), 0);
  fs::create_directories(dir / "folder.jpg");
  for (const auto& [input, says] : {std::pair{dir / "fifo.jpg", "named pipe"}, std::pair{dir / "folder.jpg", "is a folder"}}) {
    // `timeout`: a reader waiting on the pipe would hang the test suite.
    auto edit = std::async(std::launch::async, [&, input = input] {
      return run_emotune("edit " + quoted(input) + " -o " + quoted(dir / "o.jpg"));
    });
    const bool prompt = edit.wait_for(std::chrono::seconds(60)) == std::future_status::ready;
    if (!prompt) std::ofstream unblock(input);  // a writer frees a reader that did open the pipe
    ASSERT_TRUE(prompt) << "edit hangs on " << input;
    const CliRun run = edit.get();
    EXPECT_EQ(run.exit_code, 1) << run.output;
    EXPECT_TRUE(contains(run.output, input.string())) << run.output;
    EXPECT_TRUE(contains(run.output, says)) << run.output;
  }
  EXPECT_FALSE(fs::exists(dir / "o.jpg"));
}

TEST_F(UsersFiles, AFolderWhereAFileIsExpectedSaysSo) {
  fs::create_directories(dir / "walk.bvh");
  const CliRun stats = run_emotune("motion-stats " + quoted(dir / "walk.bvh"));
  EXPECT_EQ(stats.exit_code, 1) << stats.output;
  EXPECT_TRUE(contains(stats.output, "is a folder")) << stats.output;
  const CliRun landmarks = run_emotune("score " + quoted(sample) + " --landmarks " + quoted(dir));
  EXPECT_NE(landmarks.exit_code, 0) << landmarks.output;
  EXPECT_TRUE(contains(landmarks.output, "is a folder")) << landmarks.output;
  EXPECT_FALSE(contains(landmarks.output, "not found")) << landmarks.output;
  const CliRun model = run_emotune("score " + quoted(sample) + " --model " + quoted(dir));
  EXPECT_NE(model.exit_code, 0) << model.output;
  EXPECT_TRUE(contains(model.output, "is a folder")) << model.output;
}

TEST_F(UsersFiles, NumericOptionsAreUsageErrorsNamingTheOptionBeforeAnyModelLoads) {
  // A model that does not exist: a refusal that mentions it would mean it was loaded first.
  const std::string missing_model = " --model " + quoted(dir / "no_model.yml");
  const std::string edit = "edit " + quoted(sample) + " -o " + quoted(dir / "o.png") + missing_model;
  const std::string batch = "batch " + quoted(dir) + " " + quoted(dir / "out") + missing_model;
  const std::pair<std::string, std::string> cases[] = {
      {edit + " --happiness NaN", "--happiness"},
      {edit + " --happiness nan", "--happiness"},
      {edit + " --happiness inf", "--happiness"},
      {edit + " --happiness -inf", "--happiness"},
      {edit + " --happiness 1e400", "--happiness"},
      {edit + " --happiness ''", "--happiness"},
      {edit + " --happiness 5", "--happiness"},
      {edit + " --happiness 100", "--happiness"},
      {edit + " --happiness -3.01", "--happiness"},
      {edit + " --happiness 1x", "--happiness"},
      {edit + " --face ''", "--face"},
      {edit + " --face 1.5", "--face"},
      {batch + " --happiness inf", "--happiness"},
      {batch + " --happiness ''", "--happiness"},
      {batch + " --jobs -1", "--jobs"},
      {batch + " --jobs ''", "--jobs"},
      {batch + " --jobs 1e3", "--jobs"},
      {batch + " --shard 1/0", "--shard"},
      {"synth --action walk --emotion anger --strength nan -o " + quoted(dir / "w.bvh"), "--strength"},
      {"synth --action walk --emotion anger --strength '' -o " + quoted(dir / "w.bvh"), "--strength"},
      {"synth --action walk --emotion anger --strength 1e400 -o " + quoted(dir / "w.bvh"), "--strength"},
      {"train-face --lfw " + quoted(dir) + " -o " + quoted(dir / "m.yml") + " --ranker-c inf", "--ranker-c"},
      {"train-face --lfw " + quoted(dir) + " -o " + quoted(dir / "m.yml") + " --cluster-prior nan", "--cluster-prior"},
      {"train-face --lfw " + quoted(dir) + " -o " + quoted(dir / "m.yml") + " --jobs ''", "--jobs"},
      {"train-face --lfw " + quoted(dir) + " -o " + quoted(dir / "m.yml") + " --max-pairs 0", "--max-pairs"},
      {"eval-face --lfw " + quoted(dir) + " --fractions nan", "--fractions"},
      {"eval-edit --lfw " + quoted(dir) + " --limit ''", "--limit"},
      {"eval-edit --lfw " + quoted(dir) + " --seed -1", "--seed"},
      {"eval-edit --lfw " + quoted(dir) + " --max-gain inf", "--max-gain"},
      {"eval-edit --lfw " + quoted(dir) + " --max-shift 0", "--max-shift"},
      {"train-motion --data " + quoted(dir) + " -o " + quoted(dir / "m") + " --jobs nan", "--jobs"},
      {"eval-motion --data " + quoted(dir) + " --repeats ''", "--repeats"},
  };
  for (const auto& [arguments, option] : cases) {
    const CliRun run = run_emotune(arguments);
    EXPECT_EQ(run.exit_code, 2) << arguments << "\n" << run.output;
    EXPECT_TRUE(contains(run.output, option)) << arguments << "\n" << run.output;
    EXPECT_FALSE(contains(run.output, "no_model.yml")) << arguments << "\n" << run.output;
  }
  EXPECT_FALSE(fs::exists(dir / "o.png"));
  EXPECT_FALSE(fs::exists(dir / "out"));
  const CliRun help = run_emotune("edit --help");
  EXPECT_TRUE(contains(help.output, "-3")) << help.output;
  EXPECT_TRUE(contains(help.output, "3]")) << help.output;
}

TEST_F(UsersFiles, EveryWritingCommandKeepsExistingFilesUnlessOverwrite) {
  std::ofstream(dir / "taken.yml") << "mine";
  std::ofstream(dir / "taken.bvh") << "mine";
  // Refused before any work: the data folders named here do not even exist.
  const std::string commands[] = {
      "train-face --lfw " + quoted(dir / "no_lfw") + " -o " + quoted(dir / "taken.yml"),
      "synth --action walk --emotion anger --strength 0.5 --models " + quoted(dir / "no_models") + " -o " +
          quoted(dir / "taken.bvh"),
      "eval-edit --lfw " + quoted(dir / "no_lfw") + " --save-model " + quoted(dir / "taken.yml"),
  };
  for (const std::string& command : commands) {
    const CliRun run = run_emotune(command);
    EXPECT_NE(run.exit_code, 0) << command << "\n" << run.output;
    EXPECT_TRUE(contains(run.output, "already exists")) << command << "\n" << run.output;
  }
  EXPECT_EQ(bytes_of(dir / "taken.yml"), "mine");
  EXPECT_EQ(bytes_of(dir / "taken.bvh"), "mine");
}

TEST_F(UsersFiles, OutputNamesOf240To255BytesAreWritten) {
  need_editing();
  if (IsSkipped()) return;
  // The hidden temporary ".NAME.tmp-PID-N" used to pass the 255-byte limit from about 240 on.
  for (std::size_t length : {240, 250, 255}) {
    const fs::path out = dir / (std::string(length - 4, 'x') + ".png");
    const CliRun run = run_emotune("edit " + quoted(sample) + " -o " + quoted(out) + with_model());
    EXPECT_EQ(run.exit_code, 0) << length << "\n" << run.output;
    EXPECT_TRUE(fs::is_regular_file(out)) << length;
  }
}

TEST_F(UsersFiles, TwoBatchesIntoOneFolderDoEachPhotoOnce) {
  need_editing();
  if (IsSkipped()) return;
  fs::create_directories(dir / "in");
  const int photos = 6;
  for (int i = 0; i < photos; ++i) fs::copy_file(sample, dir / "in" / ("p" + std::to_string(i) + ".png"));
  auto batch = [&](const std::string& report) {
    return run_emotune("batch " + quoted(dir / "in") + " " + quoted(dir / "out") + " --report " +
                       quoted(dir / report) + with_model());
  };
  auto first = std::async(std::launch::async, batch, "first.json");
  auto second = std::async(std::launch::async, batch, "second.json");
  const CliRun a = first.get(), b = second.get();
  EXPECT_EQ(a.exit_code, 0) << a.output;  // the other run's photos are skipped, not failed
  EXPECT_EQ(b.exit_code, 0) << b.output;
  const nlohmann::json ra = nlohmann::json::parse(bytes_of(dir / "first.json"));
  const nlohmann::json rb = nlohmann::json::parse(bytes_of(dir / "second.json"));
  EXPECT_EQ(ra["failed"], 0);
  EXPECT_EQ(rb["failed"], 0);
  EXPECT_EQ(ra["done"].get<int>() + rb["done"].get<int>(), photos);  // the pair did the work once
  for (int i = 0; i < photos; ++i) EXPECT_TRUE(fs::is_regular_file(dir / "out" / ("p" + std::to_string(i) + ".png")));
}
