#pragma once
// What the fuzz targets share: the input as text, and the name a model file's text gets so
// that its parser is the one the bytes look like (core's parse_model_text picks it by name).
#include <cstddef>
#include <cstdint>
#include <string>

namespace emotune::fuzz {

inline std::string as_text(const std::uint8_t* data, std::size_t size) {
  return std::string(reinterpret_cast<const char*>(data), size);
}

// "fuzz.json" for text starting with '{', "fuzz.xml" for '<', else "fuzz.yml".
inline std::string model_file_name(const std::string& text) {
  if (!text.empty() && text[0] == '{') return "fuzz.json";
  if (!text.empty() && text[0] == '<') return "fuzz.xml";
  return "fuzz.yml";
}

}  // namespace emotune::fuzz
