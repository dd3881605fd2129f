#pragma once
// Line splitting and locale-independent number parsing shared by the motion readers.
#include <charconv>
#include <cmath>
#include <string>
#include <string_view>
#include <vector>

namespace emotune::motion::detail {

// Whitespace-separated tokens of one line (spaces, tabs, a trailing CR).
inline std::vector<std::string_view> split_tokens(std::string_view line) {
  std::vector<std::string_view> tokens;
  std::size_t i = 0;
  while (i < line.size()) {
    while (i < line.size() && (line[i] == ' ' || line[i] == '\t' || line[i] == '\r')) ++i;
    std::size_t j = i;
    while (j < line.size() && line[j] != ' ' && line[j] != '\t' && line[j] != '\r') ++j;
    if (j > i) tokens.push_back(line.substr(i, j - i));
    i = j;
  }
  return tokens;
}

// The lines of a text, without their end-of-line characters.
inline std::vector<std::string_view> split_lines(std::string_view text) {
  std::vector<std::string_view> lines;
  std::size_t start = 0;
  while (start <= text.size()) {
    const std::size_t end = text.find('\n', start);
    if (end == std::string_view::npos) {
      if (start < text.size()) lines.push_back(text.substr(start));
      break;
    }
    lines.push_back(text.substr(start, end - start));
    start = end + 1;
  }
  return lines;
}

// True when the whole token is a finite number (std::from_chars: no locale, no allocation).
inline bool parse_finite(std::string_view token, double* out) {
  if (!token.empty() && token.front() == '+') token.remove_prefix(1);
  const char* end = token.data() + token.size();
  const auto result = std::from_chars(token.data(), end, *out);
  return result.ec == std::errc() && result.ptr == end && std::isfinite(*out);
}

std::string read_text_file(const std::string& path);  // throws FileError (read_input_text)
// Writes `text` to a temporary name beside `path`, then renames it into place.
void write_text_file_atomically(const std::string& path, const std::string& text);

}  // namespace emotune::motion::detail
