// Checks on the full LFW data (skipped without ../shared/data/lfw): the shipped model
// and a training run on a sample of the Kumar-labelled faces.
#include <gtest/gtest.h>

#include <filesystem>
#include <unordered_set>

#include "emotune/core/metrics.h"
#include "emotune/core/parallel.h"
#include "emotune/face/face_editor.h"
#include "emotune/face/face_training.h"
#include "emotune/face/photo_io.h"
#include "emotune/face/lfw_dataset.h"
#include "../test_support.h"

namespace emotune {
namespace {
namespace fs = std::filesystem;

const fs::path kShippedModel = emotune::test::shipped("face/happiness.yml");

TEST(ShippedFaceModel, LoadsAndIsSmall) {
  const FaceModel m = load_face_model(kShippedModel.string());
  EXPECT_EQ(m.attribute, "happiness");
  EXPECT_EQ(m.clusters.size(), 12);
  EXPECT_LE(fs::file_size(kShippedModel), 1u << 20);
}

// Every 8th Kumar-labelled image (about 375 faces of the 62 people), landmarks cached
// in a temporary file.
class LfwSample : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    if (test::shared_data_dir().empty() || test::landmark_model().empty()) return;
    const fs::path lfw = test::shared_data_dir() / "lfw";
    if (!fs::exists(lfw)) return;
    const auto smiling = read_kumar_attribute((lfw / "kumar_attributes_subset.tsv").string(), "Smiling");
    std::vector<std::string> files;
    for (const auto& [file, value] : smiling) files.push_back(file);
    std::sort(files.begin(), files.end());
    std::vector<std::string> sample;
    for (std::size_t i = 0; i < files.size(); i += 8) sample.push_back(files[i]);
    cache_ = (fs::temp_directory_path() / ("emotune_lfw_sample_" + std::to_string(::getpid()) + ".yml")).string();
    LandmarkDetectorOptions o;
    o.model_path = test::landmark_model().string();
    const LandmarkCache landmarks = cached_landmarks((lfw / "images").string(), sample, cache_, o, 0);
    data_ = new FaceDataset(make_face_dataset(landmarks, smiling, {}));
  }
  static void TearDownTestSuite() {
    delete data_;
    if (!cache_.empty()) fs::remove(cache_);
  }
  void SetUp() override {
    EMOTUNE_REQUIRE_SHARED_DATA("lfw");
    EMOTUNE_REQUIRE_LANDMARK_MODEL();
    ASSERT_NE(data_, nullptr);
  }
  // Face i's strength from its cached measurements.
  static double measured_strength(const FaceModel& m, int i) {
    return m.score_measured(data_->poses.row(i).transpose(), data_->features.row(i).transpose(),
                            m.uses_appearance() ? Vector(data_->mouths.row(i).transpose()) : Vector())
        .strength;
  }
  static FaceDataset* data_;
  static std::string cache_;
};
FaceDataset* LfwSample::data_ = nullptr;
std::string LfwSample::cache_;

TEST_F(LfwSample, NearlyAllFacesAreFound) { EXPECT_GT(data_->size(), 360); }

TEST_F(LfwSample, ShippedModelOrdersKumarPairs) {
  // The shipped model saw these faces in training: this checks the file, not generalisation
  // (eval-face measures that; figures in docs/EVALUATION.md).
  const FaceModel m = load_face_model(kShippedModel.string());
  Vector strength(data_->size());
  for (int i = 0; i < data_->size(); ++i) strength[i] = measured_strength(m, i);
  const PairSet pairs = pairs_from_scores(data_->attribute, 1.0, 0.0, {1.0, 0, 1, false});
  EXPECT_GT(pairwise_accuracy(strength, pairs.ordered), 0.93);
}

TEST_F(LfwSample, TrainedOnHalfThePeopleRanksTheOtherHalf) {
  std::unordered_set<std::string> people(data_->persons.begin(), data_->persons.end());
  std::vector<std::string> sorted(people.begin(), people.end());
  std::sort(sorted.begin(), sorted.end());
  std::unordered_set<std::string> train_people;
  for (std::size_t i = 0; i < sorted.size(); i += 2) train_people.insert(sorted[i]);
  std::vector<int> train, test;
  for (int i = 0; i < data_->size(); ++i) (train_people.count(data_->persons[i]) ? train : test).push_back(i);
  FaceModelTrainer trainer;
  trainer.clustering.clusters = 3;
  const FaceModel m = trainer.train(*data_, train);
  Vector strength = Vector::Zero(data_->size());
  std::vector<double> labels(data_->attribute.size(), std::nan(""));
  for (int i : test) {
    strength[i] = measured_strength(m, i);
    labels[i] = data_->attribute[i];
  }
  const PairSet pairs = pairs_from_scores(labels, 1.0, 0.0, {1.0, 0, 1, false});
  ASSERT_GT(pairs.ordered.size(), 1000u);
  EXPECT_GT(pairwise_accuracy(strength, pairs.ordered), 0.9);
}

// The canonical score of real photos (colour, 250 x 250) is the same on many threads as
// on one: the appearance part shares no mutable state.
TEST_F(LfwSample, AppearanceScoresAreTheSameOnManyThreads) {
  FaceModelTrainer trainer;
  trainer.clustering.clusters = 3;
  const FaceModel m = trainer.train(*data_);
  ASSERT_TRUE(m.uses_appearance());
  const fs::path images = test::shared_data_dir() / "lfw/images";
  const LandmarkCache landmarks = load_landmark_cache(cache_);
  std::vector<cv::Mat> photos;
  std::vector<Landmarks> faces;
  for (std::size_t i = 0; i < landmarks.files.size() && photos.size() < 120; ++i) {
    if (!landmarks.records[i].found) continue;
    photos.push_back(detection_image(read_photo(images / landmarks.files[i]).pixels));
    faces.push_back(landmarks.records[i].landmarks);
  }
  std::vector<double> serial;
  for (std::size_t i = 0; i < photos.size(); ++i) serial.push_back(m.score(photos[i], faces[i]).score);
  std::vector<double> parallel(photos.size() * 8);
  parallel_for(parallel.size(), 4, [&](std::size_t k) {
    parallel[k] = m.score(photos[k % photos.size()], faces[k % photos.size()]).score;
  });
  int mismatches = 0;
  for (std::size_t k = 0; k < parallel.size(); ++k) mismatches += parallel[k] != serial[k % photos.size()];
  EXPECT_EQ(mismatches, 0);
}

// The face model's goals on all of LFW, identity-disjoint halves: eval-face's first split at 90 %
// of the training pairs (`emotune eval-face --repeats 1 --fractions 0.9`; docs/EVALUATION.md
// has the 3-split means). Uses the default landmark cache (built on first use, ~2 min).
TEST(LfwGoals, IdentityDisjointAccuracyReachesTheGoals) {
  EMOTUNE_REQUIRE_SHARED_DATA("lfw");
  EMOTUNE_REQUIRE_LANDMARK_MODEL();
  const fs::path lfw = test::shared_data_dir() / "lfw";
  const std::string images = (lfw / "images").string();
  LandmarkDetectorOptions o;
  o.model_path = test::landmark_model().string();
  const LandmarkCache landmarks =
      cached_landmarks(images, list_lfw_images(lfw.string()), default_landmark_cache_path(images), o, 0);
  const FaceDataset data = make_face_dataset(landmarks, read_kumar_attribute((lfw / "kumar_attributes_subset.tsv").string(), "Smiling"),
                                             read_expressions((lfw / "expressions.csv").string()));
  FaceEvaluationSettings settings;
  settings.repeats = 1;
  settings.fractions = {0.9};
  const FaceEvaluationRow row = evaluate_face_model(data, FaceModelTrainer{}, settings).identity_split.at(0);
  EXPECT_GE(row.model.attribute_05, 0.92);
  EXPECT_GE(row.model.attribute_10, 0.97);
  EXPECT_GE(row.model.expression, 0.965);
  EXPECT_GE(row.model.attribute_05, row.baseline.attribute_05);
  EXPECT_GE(row.model.attribute_10, row.baseline.attribute_10);
  EXPECT_GE(row.model.expression, row.baseline.expression);
  std::printf("identity-disjoint, one split, 90 %%: %.2f / %.2f / %.2f %% (ridge %.2f / %.2f / %.2f %%)\n",
              100 * row.model.attribute_05, 100 * row.model.attribute_10, 100 * row.model.expression,
              100 * row.baseline.attribute_05, 100 * row.baseline.attribute_10, 100 * row.baseline.expression);
}

}  // namespace
}  // namespace emotune
