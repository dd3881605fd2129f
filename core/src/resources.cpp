#include "emotune/core/resources.h"

#include <cstdlib>
#include <system_error>

namespace fs = std::filesystem;

namespace emotune {

namespace {
const char* variable(const char* name) {
  const char* value = name ? std::getenv(name) : nullptr;
  return value && *value ? value : nullptr;
}
}  // namespace

fs::path resources_dir() {
  std::error_code ec;
  if (const char* env = variable("EMOTUNE_RESOURCES"); env && fs::is_directory(env, ec))
    return fs::absolute(env, ec);
  // Linux names the running program here whatever argv[0] says.
  const fs::path program = fs::read_symlink("/proc/self/exe", ec);
  if (ec) return {};
  fs::path dir = program.parent_path();
  for (int level = 0; level < 4 && !dir.empty(); ++level) {
    const fs::path candidate = dir / "share" / "emotune";
    if (fs::is_directory(candidate, ec)) return fs::weakly_canonical(candidate, ec);
    if (dir == dir.root_path()) break;
    dir = dir.parent_path();
  }
  return {};
}

fs::path shipped_resource(const std::string& relative, const char* override_variable) {
  if (const char* env = variable(override_variable)) return env;
  const fs::path dir = resources_dir();
  if (dir.empty()) return {};
  std::error_code ec;
  const fs::path entry = dir / relative;
  return fs::exists(entry, ec) ? entry : fs::path();
}

}  // namespace emotune
