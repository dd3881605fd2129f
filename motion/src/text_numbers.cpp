#include "text_numbers.h"

#include "emotune/core/safe_file.h"

namespace emotune::motion::detail {

std::string read_text_file(const std::string& path) { return read_input_text(path); }

void write_text_file_atomically(const std::string& path, const std::string& text) {
  write_file_atomically(path, text, true);  // whether a file may be replaced is the caller's rule
}

}  // namespace emotune::motion::detail
