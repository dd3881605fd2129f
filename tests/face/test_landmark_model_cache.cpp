// The landmark model cache: made from the dlib .dat on first use, reused, rebuilt when the
// .dat changes or the cache is damaged, skipped silently when it cannot be written, and
// giving the very same landmarks as the .dat.
#include <gtest/gtest.h>

#include <chrono>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <functional>


#include "emotune/face/landmark_detector.h"
#include "emotune/face/model_cache.h"
#include "../photo_support.h"
#include "../test_support.h"

namespace emotune {
namespace {
namespace fs = std::filesystem;

// A folder of its own per test, removed afterwards.
class LandmarkModelCache : public ::testing::Test {
 protected:
  void SetUp() override {
    if (test::landmark_model().empty())
      GTEST_SKIP() << "SKIPPED: needs the dlib 68-point landmark model (Debian package libdlib-data)";
    dir = fs::temp_directory_path() /
          ("emotune_model_cache_" + std::to_string(::getpid()) + "_" +
           ::testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::remove_all(dir);
    fs::create_directories(dir);
  }
  void TearDown() override {
    if (!dir.empty()) fs::remove_all(dir);
  }
  LandmarkDetector detector(const fs::path& cache, const fs::path& model = test::landmark_model()) const {
    LandmarkDetectorOptions o;
    o.model_path = model.string();
    o.cache_directory = cache.string();
    return LandmarkDetector(o);
  }
  // The cache files in `cache`.
  static std::vector<fs::path> cache_files(const fs::path& cache) {
    std::vector<fs::path> files;
    for (const auto& e : fs::directory_iterator(cache))
      if (e.path().filename().string().rfind("shape_predictor-", 0) == 0) files.push_back(e.path());
    return files;
  }
  fs::path dir;
};

// The fixture faces and their boxes as the HOG detector finds them.
struct FixtureFace {
  cv::Mat image;
  cv::Rect box;
};
const std::vector<FixtureFace>& fixture_faces() {
  static const std::vector<FixtureFace> faces = [] {
    std::vector<FixtureFace> out;
    LandmarkDetectorOptions o;
    o.use_cache = false;
    LandmarkDetector d(o);
    for (const auto& e : fs::recursive_directory_iterator(test::fixture("face/lfw/images"))) {
      if (e.path().extension() != ".jpg") continue;
      const cv::Mat image = test::read_bgr(e.path());
      for (const DetectedFace& f : d.detect(image)) out.push_back({image, f.box});
    }
    return out;
  }();
  return faces;
}

// The landmarks of the .dat itself (no cache involved) on every fixture face.
const std::vector<Landmarks>& reference_landmarks() {
  static const std::vector<Landmarks> landmarks = [] {
    LandmarkDetectorOptions o;
    o.use_cache = false;
    const LandmarkDetector d(o);
    EXPECT_EQ(d.model_source(), LandmarkModelSource::kModelFileOnly);
    std::vector<Landmarks> out;
    for (const FixtureFace& f : fixture_faces()) out.push_back(d.fit(f.image, f.box));
    return out;
  }();
  return landmarks;
}

// Every landmark of `d` on the fixture faces equals the .dat's, to the bit.
void expect_reference_landmarks(const LandmarkDetector& d) {
  ASSERT_GE(fixture_faces().size(), 6u);
  for (std::size_t i = 0; i < fixture_faces().size(); ++i) {
    const Landmarks got = d.fit(fixture_faces()[i].image, fixture_faces()[i].box);
    EXPECT_EQ(std::memcmp(got.data(), reference_landmarks()[i].data(), sizeof(Landmarks)), 0) << "face " << i;
  }
}

TEST_F(LandmarkModelCache, IsMadeOnceThenReusedWithTheSameLandmarksToTheBit) {
  const LandmarkDetector first = detector(dir);
  EXPECT_EQ(first.model_source(), LandmarkModelSource::kModelFileCached);
  ASSERT_EQ(cache_files(dir).size(), 1u);
  const auto written = fs::last_write_time(cache_files(dir).front());
  expect_reference_landmarks(first);
  const LandmarkDetector second = detector(dir);
  EXPECT_EQ(second.model_source(), LandmarkModelSource::kCache);
  EXPECT_EQ(fs::last_write_time(cache_files(dir).front()), written);  // read, not written again
  expect_reference_landmarks(second);
  const LandmarkDetector copy = second;  // clones share the mapped predictor
  EXPECT_EQ(copy.model_source(), LandmarkModelSource::kCache);
  expect_reference_landmarks(copy);
}

TEST_F(LandmarkModelCache, IsRebuiltWhenTheModelFileChanges) {
  const fs::path model = dir / "landmarks.dat";
  fs::copy_file(test::landmark_model(), model);
  const fs::path cache = dir / "cache";
  EXPECT_EQ(detector(cache, model).model_source(), LandmarkModelSource::kModelFileCached);
  EXPECT_EQ(detector(cache, model).model_source(), LandmarkModelSource::kCache);
  fs::last_write_time(model, fs::last_write_time(model) + std::chrono::seconds(5));
  const LandmarkDetector changed = detector(cache, model);
  EXPECT_EQ(changed.model_source(), LandmarkModelSource::kModelFileCached);
  expect_reference_landmarks(changed);
  EXPECT_EQ(detector(cache, model).model_source(), LandmarkModelSource::kCache);
  EXPECT_EQ(cache_files(cache).size(), 1u);  // one cache per model path, replaced
  fs::remove(model);
  EXPECT_THROW(detector(cache, model), LandmarkModelError);  // a cache never stands in for a missing .dat
}

TEST_F(LandmarkModelCache, IsRebuiltWhenTruncatedOrCorrupt) {
  EXPECT_EQ(detector(dir).model_source(), LandmarkModelSource::kModelFileCached);
  const fs::path file = cache_files(dir).front();
  const auto size = fs::file_size(file);
  const auto damage = [&](const std::function<void()>& how, const char* what) {
    how();
    const LandmarkDetector d = detector(dir);
    EXPECT_EQ(d.model_source(), LandmarkModelSource::kModelFileCached) << what;
    EXPECT_EQ(fs::file_size(file), size) << what;
    expect_reference_landmarks(d);
  };
  damage([&] { fs::resize_file(file, size / 2); }, "truncated");
  damage([&] { fs::resize_file(file, 100); }, "truncated in the header");
  damage([&] { std::ofstream(file, std::ios::binary) << "not a cache"; }, "another file");
  damage(
      [&] {  // one bit of a split feature index, in the middle of the structure
        std::fstream f(file, std::ios::in | std::ios::out | std::ios::binary);
        f.seekg(200000);
        char c = 0;
        f.read(&c, 1);
        c ^= 0x10;
        f.seekp(200000);
        f.write(&c, 1);
      },
      "a flipped bit");
  damage([&] { fs::resize_file(file, size + 8); }, "padded");
  EXPECT_EQ(detector(dir).model_source(), LandmarkModelSource::kCache);
}

TEST_F(LandmarkModelCache, AFolderThatCannotBeWrittenFallsBackToTheModelFileSilently) {
  const fs::path not_a_folder = dir / "file";
  std::ofstream(not_a_folder) << "a file where the cache folder would be";
  const LandmarkDetector d = detector(not_a_folder / "emotune");
  EXPECT_EQ(d.model_source(), LandmarkModelSource::kModelFileOnly);
  expect_reference_landmarks(d);
  EXPECT_EQ(fs::file_size(not_a_folder), 38u);  // nothing written over it
}

TEST(ModelCacheDirectory, FollowsXdgCacheHomeThenHome) {
  const std::string xdg = std::getenv("XDG_CACHE_HOME") ? std::getenv("XDG_CACHE_HOME") : "";
  const std::string home = std::getenv("HOME") ? std::getenv("HOME") : "";
  ::setenv("XDG_CACHE_HOME", "/x/cache", 1);
  ::setenv("HOME", "/home/someone", 1);
  EXPECT_EQ(model_cache_directory(), "/x/cache/emotune");
  EXPECT_EQ(resolve_model_cache_directory("/elsewhere"), "/elsewhere");
  ::unsetenv("XDG_CACHE_HOME");
  EXPECT_EQ(model_cache_directory(), "/home/someone/.cache/emotune");
  ::unsetenv("HOME");
  EXPECT_EQ(model_cache_directory(), "");
  if (!xdg.empty()) ::setenv("XDG_CACHE_HOME", xdg.c_str(), 1);
  if (!home.empty()) ::setenv("HOME", home.c_str(), 1);
}

}  // namespace
}  // namespace emotune
