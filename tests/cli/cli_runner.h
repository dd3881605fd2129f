#pragma once
// Runs the built `emotune` binary for the CLI test suites.
#include <sys/wait.h>

#include <array>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <string>

namespace emotune::test {

struct CliRun {
  int exit_code = -1;
  std::string output;
};

enum class CliStderr { Merged, ToTestLog };

// `arguments` go to the shell as they are (quote paths with quoted()). With Merged the
// output holds stdout and stderr; with ToTestLog only stdout (stderr reaches the test log).
inline CliRun run_emotune(const std::string& arguments, CliStderr stderr_mode = CliStderr::Merged) {
  std::string command = std::string(EMOTUNE_BINARY_DIR) + "/cli/emotune " + arguments;
  if (stderr_mode == CliStderr::Merged) command += " 2>&1";
  CliRun run;
  FILE* pipe = popen(command.c_str(), "r");
  if (!pipe) return run;
  std::array<char, 4096> buffer{};
  while (fgets(buffer.data(), buffer.size(), pipe)) run.output += buffer.data();
  const int status = pclose(pipe);
  run.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  return run;
}

inline std::string quoted(const std::filesystem::path& p) { return "'" + p.string() + "'"; }

// The whole content of `file` ("" when it cannot be read).
inline std::string bytes_of(const std::filesystem::path& file) {
  std::ifstream in(file, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), {}};
}

}  // namespace emotune::test
