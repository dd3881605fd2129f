// Placeholder registration until the motion subcommands land (being written now).
#include "commands.h"

namespace emotune::cli {
void add_motion_commands(CLI::App&, int&) {}
}  // namespace emotune::cli
