// `emotune score`, `train-face` and `eval-face` as a user runs them: JSON lines, exit
// codes, a clear error per bad file while the rest are still scored.
#include <gtest/gtest.h>
#include <sys/wait.h>

#include <array>
#include <cstdio>
#include <filesystem>
#include <sstream>

#include <nlohmann/json.hpp>

#include "../test_support.h"
#include "cli_runner.h"
#include "emotune/face/face_model.h"

namespace fs = std::filesystem;

namespace {

using emotune::test::CliRun;
using emotune::test::quoted;

// stdout only: the JSON lines; stderr goes to the test log.
CliRun run_emotune(const std::string& arguments) {
  return emotune::test::run_emotune(arguments, emotune::test::CliStderr::ToTestLog);
}

std::vector<nlohmann::json> json_lines(const std::string& text) {
  std::vector<nlohmann::json> lines;
  std::istringstream in(text);
  std::string line;
  while (std::getline(in, line))
    if (!line.empty()) lines.push_back(nlohmann::json::parse(line));
  return lines;
}

const fs::path kModel = emotune::test::shipped("face/happiness.yml");

class ScoreCommand : public ::testing::Test {
 protected:
  void SetUp() override { EMOTUNE_REQUIRE_LANDMARK_MODEL(); }
};

TEST_F(ScoreCommand, ScoresGoodFilesAndNamesEachBadOne) {
  const fs::path face = emotune::test::fixture("face/lfw/images/Andre_Agassi/Andre_Agassi_0002.jpg");
  const std::vector<std::pair<fs::path, std::string>> bad = {
      {emotune::test::fixture("face/no_face.png"), "no face"},
      {emotune::test::fixture("face_edit/empty.jpg"), "empty"},
      {emotune::test::fixture("face_edit/not_an_image.jpg"), "not an image"},
      {emotune::test::fixture("face_edit/huge.png"), "refused before decoding"},
      {emotune::test::fixture("face_edit/truncated.jpg"), "truncated"},
      {"/nonexistent/photo.jpg", "no such file"}};
  std::string args = "score --json --model " + quoted(kModel) + " " + quoted(face);
  for (const auto& [file, _] : bad) args += " " + quoted(file);
  args += " " + quoted(emotune::test::fixture("face/grey_face.jpg")) + " " +
          quoted(emotune::test::fixture("face/face16.png"));
  const CliRun run = run_emotune(args);
  EXPECT_EQ(run.exit_code, 1);
  const auto lines = json_lines(run.output);
  ASSERT_EQ(lines.size(), bad.size() + 3);
  // the good ones, first and last two (grey and 16-bit photos are scored too)
  for (const std::size_t i : {std::size_t{0}, lines.size() - 2, lines.size() - 1}) {
    const auto& l = lines[i];
    EXPECT_TRUE(l["error"].is_null()) << l.dump();
    ASSERT_EQ(l["faces"].size(), 1u) << l.dump();
    const auto& f = l["faces"][0];
    EXPECT_EQ(f["box"].size(), 4u);
    EXPECT_EQ(f["landmarks"].size(), 68u);
    EXPECT_GE(f["cluster"].get<int>(), 0);
    EXPECT_LT(f["cluster"].get<int>(), 12);
    EXPECT_TRUE(f["happiness"].is_number());
  }
  EXPECT_GT(lines[0]["faces"][0]["happiness"].get<double>(), 1.0);  // Kumar's most smiling faces
  for (std::size_t i = 0; i < bad.size(); ++i) {
    const auto& l = lines[i + 1];
    EXPECT_EQ(l["file"], bad[i].first.string());
    ASSERT_TRUE(l["error"].is_string()) << l.dump();
    const std::string error = l["error"];
    EXPECT_NE(error.find(bad[i].first.filename().string()), std::string::npos) << error;
    EXPECT_NE(error.find(bad[i].second), std::string::npos) << error;
    EXPECT_TRUE(l["faces"].empty());
  }
}

TEST_F(ScoreCommand, SmilingOutscoresNeutral) {
  const CliRun run = run_emotune(
      "score --json --model " + quoted(kModel) + " " +
      quoted(emotune::test::fixture("face/lfw/images/Jennifer_Lopez/Jennifer_Lopez_0001.jpg")) + " " +
      quoted(emotune::test::fixture("face/lfw/images/Pete_Sampras/Pete_Sampras_0005.jpg")));
  ASSERT_EQ(run.exit_code, 0);
  const auto lines = json_lines(run.output);
  ASSERT_EQ(lines.size(), 2u);
  EXPECT_GT(lines[0]["faces"][0]["happiness"].get<double>(), lines[1]["faces"][0]["happiness"].get<double>());
}

TEST_F(ScoreCommand, WholeImageFaceAndDefaultModel) {
  // default model: found relative to the executable or the source tree
  const CliRun run = run_emotune("score --json --whole-image-face " +
                                 quoted(emotune::test::fixture("face/no_face.png")));
  EXPECT_EQ(run.exit_code, 0);
  const auto lines = json_lines(run.output);
  ASSERT_EQ(lines.size(), 1u);
  ASSERT_EQ(lines[0]["faces"].size(), 1u);
  EXPECT_EQ(lines[0]["faces"][0]["box"], nlohmann::json({0, 0, 96, 96}));
}

TEST(FaceCommands, MissingModelOrLandmarksAreClearErrors) {
  CliRun run = run_emotune("score --model /nonexistent/model.yml x.jpg 2>&1");
  EXPECT_EQ(run.exit_code, 1);
  EXPECT_NE(run.output.find("/nonexistent/model.yml"), std::string::npos) << run.output;
  run = run_emotune("score --model " + quoted(kModel) + " --landmarks /nonexistent/lm.dat x.jpg 2>&1");
  EXPECT_EQ(run.exit_code, 1);
  EXPECT_NE(run.output.find("libdlib-data"), std::string::npos) << run.output;
  EXPECT_EQ(run_emotune("train-face -o x.yml 2>&1").exit_code, 2);  // --lfw is required
  EXPECT_EQ(run_emotune("score 2>&1").exit_code, 2);
}

TEST(FaceCommands, TrainFaceOnTheFixtureWritesALoadableModel) {
  EMOTUNE_REQUIRE_LANDMARK_MODEL();
  const fs::path dir = fs::temp_directory_path() / ("emotune_cli_face_" + std::to_string(::getpid()));
  fs::create_directories(dir);
  const fs::path model = dir / "mouth.yml";
  const CliRun run = run_emotune("train-face --lfw " + quoted(emotune::test::fixture("face/lfw")) +
                                 " --attribute 'Mouth Wide Open' --clusters 2 --cache " + quoted(dir / "c.yml") +
                                 " -o " + quoted(model) + " 2>&1");
  EXPECT_EQ(run.exit_code, 0) << run.output;
  const emotune::FaceModel m = emotune::load_face_model(model.string());
  EXPECT_EQ(m.attribute, "Mouth Wide Open");
  EXPECT_EQ(m.clusters.size(), 2);
  EXPECT_TRUE(fs::exists(dir / "c.yml"));
  fs::remove_all(dir);
}

}  // namespace
