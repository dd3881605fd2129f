#pragma once
// Helpers shared by the test suites: where the fixtures and the full data sets are.
#include <gtest/gtest.h>

#include <cstdlib>
#include <filesystem>
#include <string>

#include "emotune/core/resources.h"

namespace emotune::test {

// A file Emotune ships (e.g. "samples/astronaut.png"), found by the product's own lookup
// (emotune/core/resources.h): from a test program that is the build tree's share/emotune.
inline std::filesystem::path shipped(const std::string& relative) {
  const std::filesystem::path dir = emotune::resources_dir();
  return dir.empty() ? std::filesystem::path() : dir / relative;
}

// Small fixtures committed in tests/data.
inline std::filesystem::path fixture(const std::string& relative) {
  return std::filesystem::path(EMOTUNE_TEST_DATA_DIR) / relative;
}

// The full data sets: $EMOTUNE_DATA, else ../shared/data beside the checkout.
// Empty when neither exists.
inline std::filesystem::path shared_data_dir() {
  if (const char* env = std::getenv("EMOTUNE_DATA"); env && *env) {
    if (std::filesystem::is_directory(env)) return env;
  }
  const auto beside = std::filesystem::path(EMOTUNE_SOURCE_DIR).parent_path() / "shared" / "data";
  if (std::filesystem::is_directory(beside)) return beside;
  return {};
}

// The landmark model: $EMOTUNE_LANDMARKS, else Debian's libdlib-data path. Empty if absent.
inline std::filesystem::path landmark_model() {
  if (const char* env = std::getenv("EMOTUNE_LANDMARKS"); env && *env) {
    if (std::filesystem::exists(env)) return env;
  }
  const std::filesystem::path debian = "/usr/share/dlib/shape_predictor_68_face_landmarks.dat";
  if (std::filesystem::exists(debian)) return debian;
  return {};
}

// Sets an environment variable for the life of the object.
class ScopedEnv {
 public:
  ScopedEnv(const char* name, const std::string& value) : name_(name) {
    if (const char* old = std::getenv(name)) old_ = old, had_ = true;
    ::setenv(name, value.c_str(), 1);
  }
  ~ScopedEnv() {
    if (had_)
      ::setenv(name_, old_.c_str(), 1);
    else
      ::unsetenv(name_);
  }

 private:
  const char* name_;
  std::string old_;
  bool had_ = false;
};

}  // namespace emotune::test

// Skips the current test, saying exactly what is missing, when the full data set
// (../shared/data or $EMOTUNE_DATA) holds no `sub` folder.
#define EMOTUNE_REQUIRE_SHARED_DATA(sub)                                                      \
  do {                                                                                        \
    const auto emotune_data_dir_ = ::emotune::test::shared_data_dir();                        \
    if (emotune_data_dir_.empty() || !std::filesystem::exists(emotune_data_dir_ / (sub)))     \
      GTEST_SKIP() << "SKIPPED: needs the full data set '" << (sub)                           \
                   << "' at ../shared/data or $EMOTUNE_DATA (not found)";                     \
  } while (0)

#define EMOTUNE_REQUIRE_LANDMARK_MODEL()                                                      \
  do {                                                                                        \
    if (::emotune::test::landmark_model().empty())                                            \
      GTEST_SKIP() << "SKIPPED: needs the dlib 68-point landmark model (Debian package "      \
                      "libdlib-data, or $EMOTUNE_LANDMARKS)";                                 \
  } while (0)
