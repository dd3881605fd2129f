#include "emotune/core/errors.h"

namespace emotune {
namespace {
std::string describe(const std::string& file, const std::string& place, const std::string& problem) {
  return place.empty() ? file + ": " + problem : file + ": " + place + ": " + problem;
}
}  // namespace

FormatError::FormatError(const std::string& file, const std::string& place, const std::string& problem)
    : FormatError(file, place, problem, describe(file, place, problem)) {}

FormatError::FormatError(const std::string& file, const std::string& place, const std::string& problem,
                         const std::string& what)
    : std::runtime_error(what), file_(file), place_(place), problem_(problem) {}

}  // namespace emotune
