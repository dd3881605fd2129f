// emotune: command-line front end. Subcommands live in cmd_*.cpp; this file only parses.
#include <cstdio>
#include <exception>

#include "commands.h"
#include "emotune/core/process_memory.h"

int main(int argc, char** argv) {
  emotune::reuse_freed_memory();
  CLI::App app{
      "Emotune: change how happy a face looks in a photo and synthesize body motions at a "
      "chosen emotion strength (after Chan et al., CAVW 2019)."};
  app.set_version_flag("--version", EMOTUNE_VERSION);
  app.require_subcommand(1);
  int exit_code = emotune::cli::kExitOk;
  emotune::cli::add_face_commands(app, exit_code);
  emotune::cli::add_edit_commands(app, exit_code);
  emotune::cli::add_motion_commands(app, exit_code);
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    const int code = app.exit(e);
    return code == 0 ? 0 : emotune::cli::kExitUsage;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "emotune: error: %s\n", e.what());
    return emotune::cli::kExitSomeFailed;
  }
  return exit_code;
}
