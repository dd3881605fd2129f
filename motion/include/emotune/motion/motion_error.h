#pragma once
// The error every motion reader throws: which file, which line (0 when the problem is not
// tied to one line) and what is wrong. what() reads "file:line: problem".
#include <stdexcept>
#include <string>

namespace emotune::motion {

class MotionFormatError : public std::runtime_error {
 public:
  MotionFormatError(const std::string& file, int line, const std::string& problem);
  const std::string& file() const { return file_; }
  int line() const { return line_; }
  const std::string& problem() const { return problem_; }

 private:
  std::string file_;
  int line_;
  std::string problem_;
};

}  // namespace emotune::motion
