#include "emotune/motion/motion_error.h"

namespace emotune::motion {

namespace {
std::string describe(const std::string& file, int line, const std::string& problem) {
  return line > 0 ? file + ":" + std::to_string(line) + ": " + problem : file + ": " + problem;
}
}  // namespace

MotionFormatError::MotionFormatError(const std::string& file, int line, const std::string& problem)
    : std::runtime_error(describe(file, line, problem)), file_(file), line_(line), problem_(problem) {}

}  // namespace emotune::motion
