#include "model_text_check.h"

#include <cctype>
#include <cerrno>
#include <climits>
#include <cstdlib>

#include "emotune/core/model_io.h"

namespace emotune::detail {
namespace {

bool is_token_char(char c) {
  return std::isalnum(static_cast<unsigned char>(c)) || c == '_' || c == '.' || c == '+' || c == '-';
}

bool is_blank(char c) { return c == ' ' || c == '\t' || c == '\r'; }

// The line around `at`, trimmed and cut short, to show which field is meant.
std::string line_around(const std::string& text, std::size_t at) {
  std::size_t begin = text.rfind('\n', at);
  begin = begin == std::string::npos ? 0 : begin + 1;
  std::size_t end = text.find('\n', at);
  if (end == std::string::npos) end = text.size();
  while (begin < end && is_blank(text[begin])) ++begin;
  while (end > begin && is_blank(text[end - 1])) --end;
  constexpr std::size_t kShown = 60;
  return end - begin > kShown ? text.substr(begin, kShown) + "..." : text.substr(begin, end - begin);
}

[[noreturn]] void refuse(const std::string& text, const std::string& name, int line, std::size_t at,
                         const std::string& problem) {
  throw ModelFormatError(name, "line " + std::to_string(line), problem + " ('" + line_around(text, at) + "')");
}

// True when `token` is an integer as OpenCV reads one (strtol with base 0) that a 32-bit
// int cannot hold.
bool is_out_of_range_integer(const std::string& token) {
  errno = 0;
  char* end = nullptr;
  const long long value = std::strtoll(token.c_str(), &end, 0);
  if (end != token.c_str() + token.size()) return false;  // not an integer: a real, a name, ...
  return errno == ERANGE || value < INT_MIN || value > INT_MAX;
}

}  // namespace

void check_model_text(const std::string& text, const std::string& name) {
  const std::size_t n = text.size();
  int line = 1;
  int open = 0;         // brackets and XML elements open at this point
  int indentation = 0;  // columns of the current line's indentation
  bool in_indentation = true;
  auto deeper = [&](std::size_t at) {
    if (open + indentation > kMaxModelNesting)
      refuse(text, name, line, at, "nested deeper than " + std::to_string(kMaxModelNesting) + " levels");
  };
  for (std::size_t i = 0; i < n;) {
    const char c = text[i];
    const char before = i > 0 ? text[i - 1] : '\n';
    const char next = i + 1 < n ? text[i + 1] : '\n';
    if (c == '\n') {
      ++line, indentation = 0, in_indentation = true, ++i;
      continue;
    }
    if (in_indentation) {
      if (c == ' ' || c == '\t' || (c == '-' && (is_blank(next) || next == '\n'))) {
        ++indentation, ++i;
        deeper(i - 1);
        continue;
      }
      in_indentation = false;
    }
    const bool starts_value = std::isspace(static_cast<unsigned char>(before)) || before == ':' || before == '[' ||
                              before == '{' || before == ',' || before == '=';
    if ((c == '"' || c == '\'') && starts_value) {  // a quoted string: nothing in it is a number
      ++i;
      while (i < n && text[i] != c) {
        if (text[i] == '\\' && c == '"' && i + 1 < n) ++i;
        if (text[i] == '\n') ++line;
        ++i;
      }
      ++i;
      continue;
    }
    if (c == '#' && std::isspace(static_cast<unsigned char>(before))) {  // a comment, to the end of the line
      while (i < n && text[i] != '\n') ++i;
      continue;
    }
    if (c == '[' || c == '{' || (c == '<' && (std::isalpha(static_cast<unsigned char>(next)) || next == '_'))) {
      ++open;
      deeper(i);
    } else if (c == ']' || c == '}' || (c == '<' && next == '/') || (c == '/' && next == '>')) {
      if (open > 0) --open;
    } else if (is_token_char(c) && !is_token_char(before)) {
      std::size_t end = i;
      while (end < n && is_token_char(text[end])) ++end;
      if (std::isdigit(static_cast<unsigned char>(c)) || c == '+' || c == '-') {
        const std::string token = text.substr(i, end - i);
        if (is_out_of_range_integer(token)) refuse(text, name, line, i, "integer " + token + " does not fit in 32 bits");
      }
      i = end;
      continue;
    }
    ++i;
  }
}

}  // namespace emotune::detail
