#pragma once
// The FormatError every motion reader throws: which file, which line (0 when the problem
// is not tied to one line; place() is then empty, else "line N") and what is wrong.
// what() reads "file:line: problem", as compilers and editors expect.
//
// Thread safety: a plain value; copies may be used from any thread.
#include <string>

#include "emotune/core/errors.h"

namespace emotune::motion {

class MotionFormatError : public FormatError {
 public:
  MotionFormatError(const std::string& file, int line, const std::string& problem);
  int line() const { return line_; }

 private:
  int line_;
};

}  // namespace emotune::motion
