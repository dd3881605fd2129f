#include "emotune/motion/take_labels.h"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <stdexcept>
#include <vector>

#include "emotune/motion/emotion_scale.h"
#include "text_numbers.h"

namespace emotune::motion {

namespace {

std::string trimmed(std::string s) {
  const auto space = [](unsigned char c) { return std::isspace(c) != 0; };
  s.erase(s.begin(), std::find_if_not(s.begin(), s.end(), space));
  s.erase(std::find_if_not(s.rbegin(), s.rend(), space).base(), s.end());
  return s;
}

// One CSV line's fields (RFC 4180 quoting, "" for a quote inside quotes).
std::vector<std::string> fields_of(std::string_view line) {
  std::vector<std::string> fields(1);
  bool quoted = false;
  for (std::size_t i = 0; i < line.size(); ++i) {
    const char c = line[i];
    if (quoted && c == '"' && i + 1 < line.size() && line[i + 1] == '"') {
      fields.back() += '"', ++i;
    } else if (c == '"') {
      quoted = !quoted;
    } else if (c == ',' && !quoted) {
      fields.emplace_back();
    } else if (c != '\r' || quoted) {
      fields.back() += c;
    }
  }
  for (auto& f : fields) f = trimmed(f);
  return fields;
}

std::string lower(std::string s) {
  std::transform(s.begin(), s.end(), s.begin(), [](unsigned char c) { return std::tolower(c); });
  return s;
}

}  // namespace

std::map<std::string, TakeName> read_take_labels(const std::string& csv_path) {
  const std::string text = detail::read_text_file(csv_path);
  const auto lines = detail::split_lines(text);
  auto fail = [&](std::size_t line, const std::string& problem) {
    throw std::runtime_error(csv_path + ":" + std::to_string(line + 1) + ": " + problem);
  };
  std::size_t header = 0;
  while (header < lines.size() && trimmed(std::string(lines[header])).empty()) ++header;
  if (header == lines.size()) fail(0, "empty file: expected a header line (file, action, class)");
  std::map<std::string, int> column;
  const auto names = fields_of(lines[header]);
  for (std::size_t i = 0; i < names.size(); ++i) column.emplace(lower(names[i]), static_cast<int>(i));
  const bool by_class = column.count("class") > 0;
  const bool by_strength = column.count("emotion") > 0 && column.count("strength") > 0;
  if (!column.count("file") || !column.count("action") || (!by_class && !by_strength))
    fail(header, "needs the columns file, action and class (or emotion and strength)");

  std::map<std::string, TakeName> labels;
  std::map<std::string, std::size_t> where;
  for (std::size_t i = header + 1; i < lines.size(); ++i) {
    if (trimmed(std::string(lines[i])).empty()) continue;
    const auto f = fields_of(lines[i]);
    auto field = [&](const std::string& name) {
      const int c = column.at(name);
      if (c >= static_cast<int>(f.size()) || f[c].empty()) fail(i, "empty " + name);
      return f[c];
    };
    const std::string file = field("file");
    TakeName label{field("action"), ""};
    if (by_class) {
      label.style = lower(field("class"));
      bool known = false;
      for (const auto& scale : emotion_scales()) known = known || scale.level(label.style) >= 0;
      if (!known) fail(i, "class '" + label.style + "' is on no emotion scale (normal, happy, sad, angry, active, exhausted)");
    } else {
      const std::string emotion = lower(field("emotion"));
      const EmotionScale* scale = find_emotion_scale(emotion);
      if (!scale) fail(i, "emotion '" + emotion + "' is not happiness, anger or energy");
      double strength = 0.0;
      const std::string s = field("strength");
      const int neutral = scale->level(scale->neutral);
      const double level = detail::parse_finite(s, &strength) ? strength + neutral : -1.0;
      if (level < 0 || level >= static_cast<double>(scale->levels.size()) || level != std::floor(level)) {
        std::string allowed;
        for (std::size_t l = 0; l < scale->levels.size(); ++l)
          allowed += (l ? ", " : "") + scale->levels[l] + " " + std::to_string(static_cast<int>(l) - neutral);
        fail(i, "strength '" + s + "' is not a class of " + emotion + " (" + allowed + ")");
      }
      label.style = scale->levels[static_cast<std::size_t>(level)];
    }
    if (!where.emplace(file, i).second)
      fail(i, "file '" + file + "' is labelled twice (first on line " + std::to_string(where[file] + 1) + ")");
    labels.emplace(file, label);
  }
  return labels;
}

}  // namespace emotune::motion
