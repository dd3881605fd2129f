#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>


#include "emotune/core/model_io.h"
#include "emotune/face/landmark_cache.h"
#include "emotune/face/lfw_dataset.h"
#include "face_model_support.h"
#include "../photo_support.h"

namespace emotune {
namespace {
namespace fs = std::filesystem;

class LfwFiles : public ::testing::Test {
 protected:
  void SetUp() override {
    dir = fs::temp_directory_path() / ("emotune_lfw_" + std::to_string(::getpid()) + "_" +
                                       ::testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::create_directories(dir);
  }
  void TearDown() override { fs::remove_all(dir); }
  fs::path write(const std::string& name, const std::string& text) {
    std::ofstream(dir / name) << text;
    return dir / name;
  }
  fs::path dir;
};

TEST(LfwDataset, ListsTheFixtureImages) {
  const auto files = list_lfw_images(test::fixture("face/lfw").string());
  ASSERT_EQ(files.size(), 6u);
  EXPECT_EQ(files.front(), "Amelie_Mauresmo/Amelie_Mauresmo_0009.jpg");
  EXPECT_EQ(lfw_person(files.front()), "Amelie_Mauresmo");
  EXPECT_THROW(list_lfw_images(test::fixture("face/none").string()), std::runtime_error);
}

TEST(LfwDataset, ReadsAnyKumarColumn) {
  const std::string tsv = test::fixture("face/lfw/kumar_attributes_subset.tsv").string();
  const auto smiling = read_kumar_attribute(tsv, "Smiling");
  ASSERT_EQ(smiling.size(), 6u);
  EXPECT_NEAR(smiling.at("Jennifer_Lopez/Jennifer_Lopez_0001.jpg"), 2.71663, 1e-6);
  const auto open = read_kumar_attribute(tsv, "Mouth Wide Open");
  EXPECT_NEAR(open.at("Pete_Sampras/Pete_Sampras_0005.jpg"), -1.051541, 1e-6);
  try {
    read_kumar_attribute(tsv, "Third Eye");
    FAIL();
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("Third Eye"), std::string::npos);
    EXPECT_NE(std::string(e.what()).find("kumar_attributes_subset.tsv"), std::string::npos);
  }
}

TEST(LfwDataset, ReadsExpressions) {
  const auto e = read_expressions(test::fixture("face/lfw/expressions.csv").string());
  ASSERT_EQ(e.size(), 6u);
  EXPECT_EQ(e.at("Pete_Sampras/Pete_Sampras_0005.jpg"), "neutral");
  EXPECT_EQ(e.at("Hans_Blix/Hans_Blix_0020.jpg"), "happiness");
}

TEST_F(LfwFiles, BadLabelFilesNameTheFileAndLine) {
  const fs::path tsv = write("k.tsv", "person\timagenum\tSmiling\nA\t1\t0.5\nB\t2\tlots\n");
  try {
    read_kumar_attribute(tsv.string(), "Smiling");
    FAIL();
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("line 3"), std::string::npos) << e.what();
  }
  EXPECT_THROW(read_kumar_attribute(write("h.tsv", "name\tSmiling\n").string(), "Smiling"), std::runtime_error);
  EXPECT_THROW(read_expressions(write("e.csv", "file,label\n").string()), std::runtime_error);
  EXPECT_THROW(read_expressions(write("f.csv", "image,emotion\nnonsense\n").string()), std::runtime_error);
  EXPECT_THROW(read_expressions((dir / "missing.csv").string()), std::runtime_error);
}

TEST_F(LfwFiles, CacheRoundTripsAndRefusesDamage) {
  std::vector<double> smile;
  LandmarkCache cache = test::synthetic_cache(5, smile);
  cache.detector = "test";
  cache.records[2].found = false;
  const fs::path file = dir / "cache.yml";
  save_landmark_cache(file.string(), cache);
  const LandmarkCache back = load_landmark_cache(file.string());
  EXPECT_EQ(back.detector, "test");
  EXPECT_EQ(back.files, cache.files);
  EXPECT_EQ(back.found_count(), 4u);
  for (std::size_t i = 0; i < cache.records.size(); ++i) {
    EXPECT_EQ(back.records[i].box, cache.records[i].box);
    for (int p = 0; p < kLandmarkCount; ++p) EXPECT_EQ(back.records[i].landmarks[p], cache.records[i].landmarks[p]);
  }
  // cut the file short: refused, naming the file
  std::ifstream in(file);
  const std::string text((std::istreambuf_iterator<char>(in)), {});
  std::ofstream(dir / "cut.yml") << text.substr(0, text.size() / 2);
  try {
    load_landmark_cache((dir / "cut.yml").string());
    FAIL();
  } catch (const ModelFormatError& e) {
    EXPECT_NE(std::string(e.what()).find("cut.yml"), std::string::npos);
  }
}

TEST(LandmarkCache, DefaultPathIsOutsideTheSourceTree) {
  const std::string path = default_landmark_cache_path("/data/lfw/images");
  EXPECT_EQ(path.find(EMOTUNE_SOURCE_DIR), std::string::npos) << path;
  EXPECT_NE(path.find("emotune"), std::string::npos);
  EXPECT_NE(path, default_landmark_cache_path("/other/lfw/images"));
}

TEST_F(LfwFiles, CachedLandmarksExtractOnceThenReuse) {
  EMOTUNE_REQUIRE_LANDMARK_MODEL();
  const std::string root = test::fixture("face/lfw/images").string();
  const auto files = list_lfw_images(test::fixture("face/lfw").string());
  const std::string cache = (dir / "c.yml").string();
  std::size_t extracted = 0;
  const LandmarkCache first =
      cached_landmarks(root, files, cache, LandmarkDetectorOptions{}, 2, [&](std::size_t, std::size_t) { ++extracted; });
  EXPECT_EQ(extracted, files.size());
  EXPECT_EQ(first.found_count(), files.size());
  extracted = 0;
  // A subset comes from the cache: nothing is extracted again.
  LandmarkDetectorOptions same;
  const LandmarkCache again = cached_landmarks(root, {files[1], files[3]}, cache, same, 2,
                                               [&](std::size_t, std::size_t) { ++extracted; });
  EXPECT_EQ(extracted, 0u);
  ASSERT_EQ(again.records.size(), 2u);
  EXPECT_EQ(again.records[1].landmarks, first.records[3].landmarks);
  EXPECT_EQ(load_landmark_cache(cache).files.size(), files.size());  // the subset never shrinks the cache
}

TEST_F(LfwFiles, CacheKeepsEachFacesMouthCrop) {
  std::vector<double> teeth;
  LandmarkCache cache = test::teeth_cache(4, teeth);
  cache.detector = "test";
  cache.records[1].found = false;
  cache.records[1].mouth_patch = cv::Mat();
  const fs::path file = dir / "cache.yml";
  save_landmark_cache(file.string(), cache);
  const LandmarkCache back = load_landmark_cache(file.string());
  ASSERT_EQ(back.records.size(), 4u);
  EXPECT_TRUE(back.records[1].mouth_patch.empty());
  for (std::size_t i : {0u, 2u, 3u}) {
    ASSERT_EQ(back.records[i].mouth_patch.size(), cv::Size(kMouthPatchWidth, kMouthPatchHeight));
    EXPECT_EQ(cv::norm(back.records[i].mouth_patch, cache.records[i].mouth_patch, cv::NORM_INF), 0.0);
  }
}

// An older cache (found faces without mouth crops, e.g. written before crops existed) gets its crops
// from the images, with a note first and no detection (no landmark model is needed).
TEST_F(LfwFiles, AnOldCacheGetsItsMouthCropsAdded) {
  std::vector<double> teeth;
  LandmarkCache cache = test::teeth_cache(3, teeth);
  const fs::path root = dir / "images";
  std::vector<cv::Mat> crops;
  for (std::size_t i = 0; i < cache.files.size(); ++i) {
    fs::create_directories((root / cache.files[i]).parent_path());
    test::write_pixels(root / cache.files[i], test::synthetic_face_image(cache.records[i].landmarks, teeth[i]));
    crops.push_back(cache.records[i].mouth_patch);
    cache.records[i].mouth_patch = cv::Mat();
  }
  LandmarkDetectorOptions options;
  options.model_path = (dir / "no-such-model.dat").string();  // never loaded: nothing is detected
  cache.detector = describe_detector(options);
  const std::string path = (dir / "old.yml").string();
  save_landmark_cache(path, cache);
  {  // the same records as a cache written before crops existed: no crop fields at all
    std::ifstream in(path);
    std::string text((std::istreambuf_iterator<char>(in)), {});
    const auto from = text.find("appearance_layout:"), to = text.find("end_of_model:");
    ASSERT_NE(from, std::string::npos);
    text.erase(from, to - from);
    std::ofstream(dir / "v1.yml") << text;
    EXPECT_EQ(load_landmark_cache((dir / "v1.yml").string()).found_count(), 3u);
  }
  std::vector<std::string> notes;
  const LandmarkCache upgraded = cached_landmarks(root.string(), cache.files, (dir / "v1.yml").string(), options, 2, {},
                                                  [&](const std::string& n) { notes.push_back(n); });
  ASSERT_EQ(notes.size(), 1u);
  EXPECT_NE(notes[0].find("no mouth crops for 3 faces"), std::string::npos) << notes[0];
  for (std::size_t i = 0; i < 3; ++i) {
    ASSERT_FALSE(upgraded.records[i].mouth_patch.empty());
    EXPECT_LT(cv::norm(upgraded.records[i].mouth_patch, crops[i], cv::NORM_L1) / crops[i].total(), 3.0);  // JPEG
  }
  // written back: the next run has nothing to add
  notes.clear();
  const LandmarkCache again = cached_landmarks(root.string(), cache.files, (dir / "v1.yml").string(), options, 2, {},
                                               [&](const std::string& n) { notes.push_back(n); });
  EXPECT_TRUE(notes.empty());
  EXPECT_EQ(cv::norm(again.records[2].mouth_patch, upgraded.records[2].mouth_patch, cv::NORM_INF), 0.0);
}

}  // namespace
}  // namespace emotune
