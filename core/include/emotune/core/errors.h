#pragma once
// The errors Emotune throws on purpose, shared by every library and front end.
//
// InvalidArgument
//   A caller broke a function's stated requirement: shapes that do not match, empty data,
//   a setting outside its range. Nothing is wrong with any file; the call is. Derives from
//   std::invalid_argument.
//
// FormatError
//   The contents of a file (or of bytes in memory) are not what its format needs. Carries
//   the file's name, the place in it (a field path such as "clusters[3].ranker.weights",
//   a line such as "line 12", or empty when the whole file is at fault) and the problem.
//   what() is "file: place: problem", or "file: problem" without a place. Derives from
//   std::runtime_error. Each reader's error is a FormatError: ModelFormatError (model
//   files, model_io.h) and motion::MotionFormatError (BVH, PTD, motion CSV).
//
// Failures of the file system (a missing, unreadable or unwritable file) and of a photo
// codec are the module's own std::runtime_error subclasses (FileError of safe_file.h,
// PhotoError, LandmarkModelError), whose what() names the file.
//
// Thread safety: these are plain values; copies may be used from any thread.
#include <stdexcept>
#include <string>

namespace emotune {

class InvalidArgument : public std::invalid_argument {
 public:
  using std::invalid_argument::invalid_argument;
};

class FormatError : public std::runtime_error {
 public:
  // ensures: file() == file, place() == place, problem() == problem, what() as above.
  FormatError(const std::string& file, const std::string& place, const std::string& problem);

  const std::string& file() const { return file_; }
  const std::string& place() const { return place_; }
  const std::string& problem() const { return problem_; }

 protected:
  // For readers whose messages follow another convention (e.g. "file:12: problem").
  FormatError(const std::string& file, const std::string& place, const std::string& problem,
              const std::string& what);

 private:
  std::string file_, place_, problem_;
};

}  // namespace emotune
