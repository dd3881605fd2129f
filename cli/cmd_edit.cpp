// Placeholder registration until the edit subcommands land (being written now).
#include "commands.h"

namespace emotune::cli {
void add_edit_commands(CLI::App&, int&) {}
}  // namespace emotune::cli
