// `emotune eval-edit` end to end on a few LFW faces: the command trains on one half of the
// people, edits faces of the other half, re-detects and re-scores them, and prints figures
// that say the edits move strength the requested way. Needs the full LFW data (CI has it).
#include <gtest/gtest.h>

#include <filesystem>

#include <nlohmann/json.hpp>

#include "../test_support.h"
#include "cli_runner.h"

namespace fs = std::filesystem;

namespace {

using emotune::test::quoted;

TEST(EvalEditCommand, EditsMoveTheReDetectedStrengthTheRequestedWay) {
  EMOTUNE_REQUIRE_SHARED_DATA("lfw");
  EMOTUNE_REQUIRE_LANDMARK_MODEL();
  const fs::path lfw = emotune::test::shared_data_dir() / "lfw";
  const fs::path model = fs::temp_directory_path() / ("emotune_eval_edit_" + std::to_string(::getpid()) + ".yml");
  // 24 faces: enough that a broken edit (wrong sign, nothing moved, lost faces) shows.
  const auto run = emotune::test::run_emotune("eval-edit --lfw " + quoted(lfw) + " --limit 24 --jobs 2 --json --save-model " +
                                                  quoted(model),
                                              emotune::test::CliStderr::ToTestLog);
  ASSERT_EQ(run.exit_code, 0) << run.output;
  const nlohmann::json r = nlohmann::json::parse(run.output);
  EXPECT_EQ(r.at("test_faces").get<int>(), 24);
  EXPECT_GE(r.at("measured").get<int>(), 22);  // nearly every edited face is found again
  EXPECT_EQ(r.at("measured").get<int>() + r.at("lost").get<int>(), 24);
  for (const nlohmann::json* loop : {&r, &r.at("open_loop")}) {
    EXPECT_GE(loop->at("sign_agreement").get<double>(), 0.8);
    EXPECT_GT(loop->at("median_achieved_over_requested").get<double>(), 0.1);
    EXPECT_LT(loop->at("median_landmark_error").get<double>(), 0.05);
    ASSERT_EQ(loop->at("per_delta").size(), 4u);
  }
  // Closing the loop must not weaken the edit it verifies.
  EXPECT_GE(r.at("median_achieved_over_requested").get<double>(),
            r.at("open_loop").at("median_achieved_over_requested").get<double>());
  // --save-model wrote a model that the next run can use instead of training again.
  ASSERT_TRUE(fs::is_regular_file(model));
  const auto again = emotune::test::run_emotune("eval-edit --lfw " + quoted(lfw) + " --limit 4 --jobs 2 --json --model " +
                                                    quoted(model),
                                                emotune::test::CliStderr::ToTestLog);
  ASSERT_EQ(again.exit_code, 0) << again.output;
  EXPECT_EQ(nlohmann::json::parse(again.output).at("test_faces").get<int>(), 4);
  fs::remove(model);
}

TEST(EvalEditCommand, AMissingLfwFolderIsNamed) {
  const auto run = emotune::test::run_emotune("eval-edit --lfw /nonexistent/lfw --limit 2");
  EXPECT_NE(run.exit_code, 0);
  EXPECT_NE(run.output.find("/nonexistent/lfw"), std::string::npos) << run.output;
}

}  // namespace
