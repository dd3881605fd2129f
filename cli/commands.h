#pragma once
// Each add_*_commands registers its subcommands on the app. A subcommand's callback
// stores its exit code in `exit_code`: 0 all done, 1 some inputs failed; usage errors
// (2) are raised by CLI11 before any callback runs.
#include <CLI/CLI.hpp>

namespace emotune::cli {

enum ExitCode : int { kExitOk = 0, kExitSomeFailed = 1, kExitUsage = 2 };

void add_face_commands(CLI::App& app, int& exit_code);    // score, train-face, eval-face
void add_edit_commands(CLI::App& app, int& exit_code);    // edit, batch
void add_motion_commands(CLI::App& app, int& exit_code);  // train-motion, eval-motion, synth, motion-stats

}  // namespace emotune::cli
