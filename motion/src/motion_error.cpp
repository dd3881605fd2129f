#include "emotune/motion/motion_error.h"

namespace emotune::motion {

namespace {
std::string describe(const std::string& file, int line, const std::string& problem) {
  return line > 0 ? file + ":" + std::to_string(line) + ": " + problem : file + ": " + problem;
}
}  // namespace

MotionFormatError::MotionFormatError(const std::string& file, int line, const std::string& problem)
    : FormatError(file, line > 0 ? "line " + std::to_string(line) : std::string(), problem,
                  describe(file, line, problem)),
      line_(line) {}

}  // namespace emotune::motion
