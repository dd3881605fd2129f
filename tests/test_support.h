#pragma once
// Helpers shared by the test suites: where the fixtures and the full data sets are.
#include <gtest/gtest.h>

#include <cstdlib>
#include <filesystem>
#include <string>

namespace emotune::test {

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
