// PTD bytes -> read_ptd. The reader takes a path only, so each input goes through one
// temporary file of this process (removed at exit). MotionFormatError is the documented
// refusal; anything else fails the run.
#include <unistd.h>

#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <string>

#include "emotune/motion/motion_error.h"
#include "emotune/motion/ptd.h"

namespace {

// The temporary file, removed when the process exits.
struct InputFile {
  const std::string path =
      (std::filesystem::temp_directory_path() / ("emotune_fuzz_ptd_" + std::to_string(::getpid()) + ".ptd")).string();
  ~InputFile() {
    std::error_code ignored;
    std::filesystem::remove(path, ignored);
  }
};

const std::string& input_path() {
  static const InputFile file;
  return file.path;
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  std::ofstream(input_path(), std::ios::binary | std::ios::trunc)
      .write(reinterpret_cast<const char*>(data), static_cast<std::streamsize>(size));
  try {
    (void)emotune::motion::read_ptd(input_path());
  } catch (const emotune::motion::MotionFormatError&) {
  }
  return 0;
}
