// Placeholder registration until the face subcommands land (being written now).
#include "commands.h"

namespace emotune::cli {
void add_face_commands(CLI::App&, int&) {}
}  // namespace emotune::cli
