// `emotune edit` and `emotune batch` as a user runs them: exit codes, JSON, reports,
// refusals with the file named, inputs untouched.
#include <gtest/gtest.h>
#include <sys/wait.h>

#include <array>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <string>
#include <vector>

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
using emotune::test::ScopedEnv;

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
    sample = emotune::test::shipped("samples/astronaut.png");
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
  // The edited photo re-scored: happier than before, the way the request went.
  ASSERT_TRUE(face["happiness_reached"].is_number()) << line;
  EXPECT_GT(face["happiness_reached"].get<double>(), face["happiness_before"].get<double>() + 0.3) << line;
  const cv::Mat before = emotune::test::read_bgr(sample), after = emotune::test::read_bgr(out);
  ASSERT_EQ(after.size(), before.size());
  EXPECT_GT(cv::norm(after, before, cv::NORM_INF), 0);
  // Corners far from the face are untouched.
  EXPECT_EQ(cv::norm(after(cv::Rect(0, 0, 100, 100)), before(cv::Rect(0, 0, 100, 100)), cv::NORM_INF), 0);
}

TEST_F(EditCommand, ZeroChangeWritesTheInputPixels) {
  const fs::path out = dir / "same.png";
  const CliRun run = run_emotune("edit " + quoted(sample) + " -o " + quoted(out) + " --happiness 0" + with_model());
  ASSERT_EQ(run.exit_code, 0) << run.output;
  EXPECT_EQ(cv::norm(emotune::test::read_bgr(out), emotune::test::read_bgr(sample), cv::NORM_INF), 0);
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
      ASSERT_EQ(f["face_results"].size(), 1u) << f;
      const auto& face = f["face_results"][0];
      EXPECT_NEAR(face["happiness_requested"].get<double>() - face["happiness_before"].get<double>(), 1.0, 2e-3);
      ASSERT_TRUE(face["happiness_reached"].is_number()) << f;
      EXPECT_GT(face["happiness_reached"].get<double>(), face["happiness_before"].get<double>() + 0.3) << f;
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

namespace {
// The files of the model cache folder whose names start with `prefix`.
std::vector<fs::path> cached(const fs::path& folder, const std::string& prefix) {
  std::vector<fs::path> files;
  std::error_code ec;
  for (const auto& e : fs::directory_iterator(folder, ec))
    if (e.path().filename().string().rfind(prefix, 0) == 0) files.push_back(e.path());
  return files;
}
}  // namespace

// Both landmark models (the shape predictor and dlib's frontal detector) are cached under
// $XDG_CACHE_HOME/emotune by the first edit, read by the next, rebuilt when damaged, and
// the edit is the same byte for byte every time, also when no cache can be written.
TEST_F(EditCommand, ModelCacheIsMadeReusedAndRebuiltWithTheSameEdit) {
  const ScopedEnv xdg("XDG_CACHE_HOME", (dir / "cache").string());
  const fs::path folder = dir / "cache" / "emotune";
  const auto edit = [&](const std::string& name) {
    const fs::path out = dir / name;
    const CliRun run = run_emotune("edit " + quoted(sample) + " -o " + quoted(out) + " --happiness 1" + with_model());
    EXPECT_EQ(run.exit_code, 0) << run.output;
    return bytes_of(out);
  };
  const std::string first = edit("1.png");
  ASSERT_FALSE(first.empty());
  ASSERT_EQ(cached(folder, "shape_predictor-").size(), 1u);
  ASSERT_EQ(cached(folder, "frontal_detector-").size(), 1u);
  const fs::path predictor = cached(folder, "shape_predictor-").front();
  const fs::path frontal = cached(folder, "frontal_detector-").front();
  const auto predictor_size = fs::file_size(predictor), frontal_size = fs::file_size(frontal);
  const auto predictor_written = fs::last_write_time(predictor), frontal_written = fs::last_write_time(frontal);
  EXPECT_EQ(edit("2.png"), first);
  EXPECT_EQ(fs::last_write_time(predictor), predictor_written);  // read, not made again
  EXPECT_EQ(fs::last_write_time(frontal), frontal_written);
  fs::resize_file(predictor, predictor_size / 3);
  fs::resize_file(frontal, frontal_size - 1);
  EXPECT_EQ(edit("3.png"), first);
  EXPECT_EQ(fs::file_size(predictor), predictor_size);
  EXPECT_EQ(fs::file_size(frontal), frontal_size);
  std::ofstream(frontal, std::ios::binary | std::ios::in | std::ios::out).seekp(100) << "XYZ";  // bytes changed, same size
  EXPECT_EQ(edit("4.png"), first);
  EXPECT_NE(bytes_of(frontal).substr(100, 3), "XYZ");  // rewritten
  {
    const ScopedEnv nowhere("XDG_CACHE_HOME", (dir / "1.png" / "not-a-folder").string());
    const fs::path out = dir / "5.png";
    const CliRun run = run_emotune("edit " + quoted(sample) + " -o " + quoted(out) + " --happiness 1" + with_model());
    EXPECT_EQ(run.exit_code, 0) << run.output;
    EXPECT_EQ(run.output.find("cache"), std::string::npos) << run.output;  // silently
    EXPECT_EQ(bytes_of(out), first);
  }
}

// --version and --help load no model: they work with none to be found, and write no cache.
TEST(CliStartup, VersionAndHelpLoadNoModel) {
  const fs::path dir = fs::temp_directory_path() / ("emotune_cli_startup_" + std::to_string(::getpid()));
  fs::remove_all(dir);
  fs::create_directories(dir);
  const ScopedEnv xdg("XDG_CACHE_HOME", dir.string());
  const ScopedEnv landmarks("EMOTUNE_LANDMARKS", (dir / "missing.dat").string());
  const ScopedEnv face("EMOTUNE_FACE_MODEL", (dir / "missing.yml").string());
  const ScopedEnv motion("EMOTUNE_MOTION_MODELS", (dir / "missing").string());
  for (const std::string args : {"--version", "--help", "edit --help", "synth --help"}) {
    const CliRun run = run_emotune(args);
    EXPECT_EQ(run.exit_code, 0) << args << ": " << run.output;
    EXPECT_EQ(run.output.find("missing"), std::string::npos) << args << ": " << run.output;
  }
  EXPECT_FALSE(fs::exists(dir / "emotune"));
  fs::remove_all(dir);
}

TEST_F(EditCommand, DamagedJpegIsRefusedWarningsAreReportedAndBatchGoesOn) {
  fs::create_directories(dir / "in");
  emotune::test::write_pixels(dir / "in" / "good.jpg", emotune::test::read_bgr(sample));
  std::string jpeg = bytes_of(dir / "in" / "good.jpg");
  std::string flipped = jpeg;
  for (std::size_t i = flipped.size() / 2; i < flipped.size() / 2 + 16; ++i) flipped[i] = static_cast<char>(~flipped[i]);
  std::ofstream(dir / "in" / "flipped.jpg", std::ios::binary) << flipped;
  ASSERT_EQ(jpeg.substr(6, 4), "JFIF");
  jpeg[11] = 2;  // an unknown JFIF major version: libjpeg warns, the pixels are fine
  std::ofstream(dir / "in" / "jfif2.jpg", std::ios::binary) << jpeg;

  const fs::path flipped_in = dir / "in" / "flipped.jpg";
  const CliRun edit = run_emotune("edit " + quoted(flipped_in) + " -o " + quoted(dir / "o.jpg") + with_model());
  EXPECT_EQ(edit.exit_code, 1) << edit.output;
  EXPECT_NE(edit.output.find("emotune edit: '" + flipped_in.string() + "': corrupt JPEG data ("), std::string::npos)
      << edit.output;
  EXPECT_EQ(edit.output.find("\nCorrupt JPEG"), std::string::npos) << "libjpeg printed: " << edit.output;
  EXPECT_EQ(edit.output.rfind("Corrupt JPEG", 0), std::string::npos) << "libjpeg printed: " << edit.output;
  EXPECT_FALSE(fs::exists(dir / "o.jpg"));

  const CliRun warned = run_emotune("edit " + quoted(dir / "in" / "jfif2.jpg") + " -o " + quoted(dir / "o.jpg") +
                                    " --json" + with_model());
  ASSERT_EQ(warned.exit_code, 0) << warned.output;
  EXPECT_EQ(warned.output.find('{'), 0u) << "something printed besides the JSON: " << warned.output;
  const nlohmann::json result = nlohmann::json::parse(warned.output.substr(warned.output.find('{')));
  ASSERT_EQ(result["warnings"].size(), 1u) << result.dump();
  EXPECT_NE(result["warnings"][0].get<std::string>().find("unknown JFIF revision"), std::string::npos);

  const fs::path report = dir / "report.json";
  const CliRun batch =
      run_emotune("batch " + quoted(dir / "in") + " " + quoted(dir / "out") + " --report " + quoted(report) + with_model());
  EXPECT_EQ(batch.exit_code, 1) << batch.output;
  const nlohmann::json doc = nlohmann::json::parse(bytes_of(report));
  EXPECT_EQ(doc["done"], 2);
  EXPECT_EQ(doc["failed"], 1);
  for (const auto& f : doc["files"]) {
    const std::string input = f["input"];
    if (input.find("flipped") != std::string::npos) {
      EXPECT_EQ(f["status"], "failed");
      EXPECT_NE(f["reason"].get<std::string>().find("corrupt JPEG data ("), std::string::npos) << f.dump();
    } else {
      EXPECT_EQ(f["status"], "done") << f.dump();
      EXPECT_EQ(f["warnings"].size(), input.find("jfif2") != std::string::npos ? 1u : 0u) << f.dump();
    }
  }
  EXPECT_FALSE(fs::exists(dir / "out" / "flipped.jpg"));
  EXPECT_TRUE(fs::exists(dir / "out" / "good.jpg"));
}
