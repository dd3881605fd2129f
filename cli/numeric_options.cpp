#include "numeric_options.h"

#include <charconv>
#include <cmath>
#include <cstdio>
#include <string>
#include <system_error>

namespace emotune::cli {
namespace {

std::string shown(const std::string& text) { return "'" + text + "'"; }

std::string number_text(double v) {
  if (std::isinf(v)) return v > 0 ? "inf" : "-inf";
  char text[32];
  std::snprintf(text, sizeof text, "%g", v);
  return text;
}

// Parses the whole of `text` (an optional leading '+' allowed) with std::from_chars.
template <class Number>
bool parse_whole(const std::string& text, Number* value, std::errc* error) {
  const char* begin = text.data();
  const char* end = begin + text.size();
  if (begin != end && *begin == '+') ++begin;
  if (begin == end) return false;
  const auto result = std::from_chars(begin, end, *value);
  *error = result.ec;
  return result.ptr == end;
}

}  // namespace

CLI::Validator number_in(double low, double high, bool infinity_allowed) {
  const std::string range = "[" + number_text(low) + ", " + number_text(high) + "]";
  return CLI::Validator(
      [low, high, infinity_allowed, range](std::string& text) -> std::string {
        double v = 0.0;
        std::errc error{};
        if (text.empty()) return "needs a number in " + range + ", got an empty value";
        if (!parse_whole(text, &v, &error) || error == std::errc::invalid_argument)
          return shown(text) + " is not a number (expected a number in " + range + ")";
        if (error == std::errc::result_out_of_range)
          return shown(text) + " is out of range (expected a number in " + range + ")";
        if (std::isnan(v)) return shown(text) + " is not a number (expected a number in " + range + ")";
        if (std::isinf(v) && !infinity_allowed)
          return shown(text) + " is not finite (expected a number in " + range + ")";
        if (v < low || v > high) return shown(text) + " is outside " + range;
        return {};
      },
      range);
}

CLI::Validator integer_in(std::int64_t low, std::int64_t high) {
  const std::string range = "[" + std::to_string(low) + ", " + std::to_string(high) + "]";
  return CLI::Validator(
      [low, high, range](std::string& text) -> std::string {
        std::int64_t v = 0;
        std::errc error{};
        if (text.empty()) return "needs a whole number in " + range + ", got an empty value";
        if (!parse_whole(text, &v, &error) || error == std::errc::invalid_argument)
          return shown(text) + " is not a whole number (expected one in " + range + ")";
        if (error == std::errc::result_out_of_range || v < low || v > high)
          return shown(text) + " is outside " + range;
        return {};
      },
      range);
}

CLI::Validator unsigned_integer() {
  return CLI::Validator(
      [](std::string& text) -> std::string {
        std::uint64_t v = 0;
        std::errc error{};
        if (text.empty()) return "needs a whole number >= 0, got an empty value";
        if (text[0] == '-' || !parse_whole(text, &v, &error) || error == std::errc::invalid_argument)
          return shown(text) + " is not a whole number >= 0";
        if (error == std::errc::result_out_of_range) return shown(text) + " is too large";
        return {};
      },
      ">= 0");
}

}  // namespace emotune::cli
