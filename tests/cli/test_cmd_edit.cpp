// `emotune edit` and `emotune batch` as a user runs them: exit codes, JSON, reports,
// refusals with the file named, inputs untouched.
#include <gtest/gtest.h>
#include <sys/wait.h>

#include <array>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iterator>

#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>

#include "../face/face_edit_support.h"
#include "cli_runner.h"
#include "emotune/face/face_model.h"

namespace fs = std::filesystem;

namespace {

using emotune::test::bytes_of;
using emotune::test::CliRun;
using emotune::test::quoted;
using emotune::test::run_emotune;

class EditCommand : public ::testing::Test {
 protected:
  void SetUp() override {
    if (emotune::test::landmark_model().empty())
      GTEST_SKIP() << "SKIPPED: needs the dlib 68-point landmark model (Debian package libdlib-data)";
    dir = fs::temp_directory_path() / ("emotune_cli_edit_" + std::to_string(::getpid()));
    fs::remove_all(dir);
    fs::create_directories(dir);
    model = dir / "smile.yml";
    emotune::save_face_model(model.string(), emotune::test::synthetic_smile_model());
    sample = fs::path(EMOTUNE_SOURCE_DIR) / "resources" / "samples" / "astronaut.png";
  }
  void TearDown() override {
    if (!dir.empty()) fs::remove_all(dir);
  }
  std::string with_model() const { return " --model " + quoted(model); }
  fs::path dir, model, sample;
};

}  // namespace

TEST_F(EditCommand, EditsAndPrintsJson) {
  const fs::path out = dir / "happier.png";
  const CliRun run = run_emotune("edit " + quoted(sample) + " -o " + quoted(out) + " --happiness 1 --json" + with_model());
  ASSERT_EQ(run.exit_code, 0) << run.output;
  const std::string line = run.output.substr(run.output.find('{'));
  const nlohmann::json result = nlohmann::json::parse(line);
  EXPECT_EQ(result["file"], sample.string());
  EXPECT_EQ(result["output"], out.string());
  EXPECT_TRUE(result["error"].is_null());
  ASSERT_EQ(result["faces"].size(), 1u);
  const auto& face = result["faces"][0];
  EXPECT_EQ(face["box"].size(), 4u);
  EXPECT_TRUE(face["cluster"].is_number_integer());
  EXPECT_NEAR(face["happiness_requested"].get<double>() - face["happiness_before"].get<double>(), 1.0, 2e-3);  // each rounded to 3 places
  EXPECT_EQ(face["moved_landmarks"].size(), 68u);
  const cv::Mat before = cv::imread(sample.string()), after = cv::imread(out.string());
  ASSERT_EQ(after.size(), before.size());
  EXPECT_GT(cv::norm(after, before, cv::NORM_INF), 0);
  // Corners far from the face are untouched.
  EXPECT_EQ(cv::norm(after(cv::Rect(0, 0, 100, 100)), before(cv::Rect(0, 0, 100, 100)), cv::NORM_INF), 0);
}

TEST_F(EditCommand, ZeroChangeWritesTheInputPixels) {
  const fs::path out = dir / "same.png";
  const CliRun run = run_emotune("edit " + quoted(sample) + " -o " + quoted(out) + " --happiness 0" + with_model());
  ASSERT_EQ(run.exit_code, 0) << run.output;
  EXPECT_EQ(cv::norm(cv::imread(out.string()), cv::imread(sample.string()), cv::NORM_INF), 0);
}

TEST_F(EditCommand, RefusesBadInputsAndOutputsNamingTheFile) {
  const fs::path copy = dir / "input.png";
  fs::copy_file(sample, copy);
  const std::string original = bytes_of(copy);
  struct Case {
    std::string arguments, names;
  };
  const fs::path pattern = emotune::test::fixture("face_edit/pattern.png");
  const fs::path truncated = emotune::test::fixture("face_edit/truncated.jpg");
  std::ofstream(dir / "plain_file") << "x";
  fs::copy_file(sample, dir / "exists.png");
  const Case cases[] = {
      {"edit " + quoted(copy) + " -o " + quoted(copy), copy.string()},                          // output = input
      {"edit " + quoted(copy) + " -o " + quoted(dir / "." / "input.png"), "input.png"},          // same, other spelling
      {"edit " + quoted(copy) + " -o " + quoted(dir / "exists.png"), "exists.png"},              // no --overwrite
      {"edit " + quoted(copy) + " -o " + quoted(dir / "missing" / "o.png"), "missing"},          // no folder
      {"edit " + quoted(copy) + " -o " + quoted(dir / "plain_file" / "o.png"), "plain_file"},    // parent is a file
      {"edit " + quoted(pattern) + " -o " + quoted(dir / "o.png"), "pattern.png"},               // no face
      {"edit " + quoted(truncated) + " -o " + quoted(dir / "o.png"), "truncated.jpg"},           // truncated
      {"edit " + quoted(dir / "nothing.png") + " -o " + quoted(dir / "o.png"), "nothing.png"},  // missing input
  };
  for (const Case& c : cases) {
    const CliRun run = run_emotune(c.arguments + with_model());
    EXPECT_EQ(run.exit_code, 1) << c.arguments << "\n" << run.output;
    EXPECT_NE(run.output.find(c.names), std::string::npos) << c.arguments << "\n" << run.output;
  }
  EXPECT_EQ(bytes_of(copy), original);
  EXPECT_FALSE(fs::exists(dir / "o.png"));
  const CliRun json = run_emotune("edit " + quoted(pattern) + " -o " + quoted(dir / "o.png") + " --json" + with_model());
  EXPECT_EQ(json.exit_code, 1);
  const nlohmann::json result = nlohmann::json::parse(json.output.substr(json.output.find('{')));
  EXPECT_NE(result["error"].get<std::string>().find("no face"), std::string::npos);
}

TEST_F(EditCommand, BatchReportsEveryFileAndRerunsSkip) {
  fs::create_directories(dir / "in" / "sub");
  fs::copy_file(sample, dir / "in" / "a.png");
  fs::copy_file(sample, dir / "in" / "sub" / "b.png");
  fs::copy_file(emotune::test::fixture("face_edit/corrupt.png"), dir / "in" / "corrupt.png");
  const fs::path report = dir / "report.json";
  const std::string batch = "batch " + quoted(dir / "in") + " " + quoted(dir / "out") + " --recursive --jobs 2" +
                            with_model() + " --report ";
  const CliRun run = run_emotune(batch + quoted(report));
  EXPECT_EQ(run.exit_code, 1) << run.output;  // one photo failed
  EXPECT_NE(run.output.find("corrupt.png"), std::string::npos) << run.output;
  nlohmann::json doc = nlohmann::json::parse(bytes_of(report));
  EXPECT_EQ(doc["done"], 2);
  EXPECT_EQ(doc["failed"], 1);
  ASSERT_EQ(doc["files"].size(), 3u);
  for (const auto& f : doc["files"]) {
    if (f["input"].get<std::string>().find("corrupt") != std::string::npos) {
      EXPECT_EQ(f["status"], "failed");
      EXPECT_FALSE(f["reason"].is_null());
    } else {
      EXPECT_EQ(f["status"], "done");
    }
  }
  EXPECT_TRUE(fs::exists(dir / "out" / "sub" / "b.png"));
  // The rerun resumes into a new report (the first one is kept: no --overwrite).
  const CliRun again = run_emotune(batch + quoted(dir / "report2.json"));
  doc = nlohmann::json::parse(bytes_of(dir / "report2.json"));
  EXPECT_EQ(doc["skipped"], 2) << again.output;
}

TEST_F(EditCommand, BatchRefusesItsInputFolderAsOutputAndBadShards) {
  fs::create_directories(dir / "in");
  fs::copy_file(sample, dir / "in" / "a.png");
  const CliRun same = run_emotune("batch " + quoted(dir / "in") + " " + quoted(dir / "in") + with_model());
  EXPECT_NE(same.exit_code, 0);
  EXPECT_NE(same.output.find("input folder"), std::string::npos) << same.output;
  const CliRun shard = run_emotune("batch " + quoted(dir / "in") + " " + quoted(dir / "out") + " --shard 3/2" + with_model());
  EXPECT_EQ(shard.exit_code, 2) << shard.output;
  const CliRun under_file = run_emotune("batch " + quoted(dir / "in") + " " + quoted(dir / "in" / "a.png" / "out") + with_model());
  EXPECT_NE(under_file.exit_code, 0);
  EXPECT_NE(under_file.output.find("not a folder"), std::string::npos) << under_file.output;
}
