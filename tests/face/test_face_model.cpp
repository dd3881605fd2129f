#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <random>

#include "emotune/core/metrics.h"
#include "emotune/core/model_io.h"
#include "emotune/face/face_training.h"
#include "face_model_support.h"

namespace emotune {
namespace {
namespace fs = std::filesystem;

struct SyntheticData {
  FaceDataset data;
  std::vector<double> smile;
};

SyntheticData synthetic_data(int n, std::uint64_t seed = 7) {
  SyntheticData s;
  const LandmarkCache cache = test::synthetic_cache(n, s.smile, seed);
  std::unordered_map<std::string, double> attribute;
  for (int i = 0; i < n; ++i) attribute[cache.files[i]] = s.smile[i];
  s.data = make_face_dataset(cache, attribute, {});
  return s;
}

FaceModelTrainer small_trainer() {
  FaceModelTrainer t;
  t.clustering.clusters = 3;
  t.ordered_threshold = 0.2;
  t.similar_threshold = 0.02;
  t.regressor.max_iterations = 50;
  return t;
}

class FaceModelTest : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    train_ = new SyntheticData(synthetic_data(240, 7));
    FaceModelTrainer per_cluster = small_trainer();
    per_cluster.cluster_statistics = true;
    model_ = new FaceModel(per_cluster.train(train_->data));
  }
  static void TearDownTestSuite() {
    delete model_;
    delete train_;
  }
  static SyntheticData* train_;
  static FaceModel* model_;
};
SyntheticData* FaceModelTest::train_ = nullptr;
FaceModel* FaceModelTest::model_ = nullptr;

TEST_F(FaceModelTest, OrdersHeldOutFacesBySmile) {
  std::vector<double> smile;
  const LandmarkCache held_out = test::synthetic_cache(120, smile, 99);
  Vector strength(120);
  for (int i = 0; i < 120; ++i) strength[i] = model_->score(held_out.records[i].landmarks).strength;
  const PairSet pairs = pairs_from_scores(smile, 0.3, 0.0, {1.0, 0, 1, false});
  EXPECT_GT(pairwise_accuracy(strength, pairs.ordered), 0.95);
}

TEST_F(FaceModelTest, ClustersFollowTheHeadTurn) {
  ASSERT_EQ(model_->clusters.size(), 3);
  ASSERT_EQ(model_->models.size(), 3u);
  std::mt19937_64 rng(3);
  const int left = model_->cluster_of(test::synthetic_face(0.0, -1.0, rng));
  const int middle = model_->cluster_of(test::synthetic_face(0.0, 0.0, rng));
  const int right = model_->cluster_of(test::synthetic_face(0.0, 1.0, rng));
  EXPECT_NE(left, middle);
  EXPECT_NE(middle, right);
  EXPECT_NE(left, right);
  int faces = 0;
  for (const auto& m : model_->models) faces += m.training_faces;
  EXPECT_EQ(faces, 240);
}

TEST_F(FaceModelTest, StrengthsAreZScoresOfTheClusterTrainingFaces) {
  std::vector<double> sum(3, 0.0), sum2(3, 0.0);
  std::vector<int> count(3, 0);
  std::vector<double> smile;
  const LandmarkCache cache = test::synthetic_cache(240, smile, 7);
  for (const auto& r : cache.records) {
    const FaceScore s = model_->score(r.landmarks);
    sum[s.cluster] += s.strength;
    sum2[s.cluster] += s.strength * s.strength;
    ++count[s.cluster];
  }
  for (int k = 0; k < 3; ++k) {
    ASSERT_GT(count[k], 10);
    EXPECT_NEAR(sum[k] / count[k], 0.0, 1e-6);
    EXPECT_NEAR(std::sqrt(sum2[k] / (count[k] - 1)), 1.0, 1e-3);
  }
}

TEST_F(FaceModelTest, MovedLandmarksChangeTheStrengthByDelta) {
  std::mt19937_64 rng(5);
  const Landmarks face = test::synthetic_face(0.0, 0.0, rng);
  EXPECT_EQ(model_->moved_landmarks(face, 0.0), face);
  const double s0 = model_->score(face).strength;
  const Landmarks happier = model_->moved_landmarks(face, 1.0);
  const Landmarks sadder = model_->moved_landmarks(face, -1.0);
  EXPECT_GT(model_->score(happier).strength, s0 + 0.5);
  EXPECT_LT(model_->score(sadder).strength, s0 - 0.5);
  for (int i = 0; i <= 16; ++i) EXPECT_EQ(happier[i], face[i]) << "jaw point " << i << " moved";
  // the smile lifts the mouth corners (image y decreases)
  EXPECT_LT(happier[48].y + happier[54].y, face[48].y + face[54].y);
}

TEST_F(FaceModelTest, SavesAndLoadsOneSmallFile) {
  const fs::path file = fs::temp_directory_path() / ("emotune_face_model_" + std::to_string(::getpid()) + ".yml");
  save_face_model(file.string(), *model_);
  EXPECT_LT(fs::file_size(file), 1u << 20);
  const FaceModel loaded = load_face_model(file.string());
  EXPECT_EQ(loaded.attribute, model_->attribute);
  std::mt19937_64 rng(8);
  for (int i = 0; i < 10; ++i) {
    const Landmarks face = test::synthetic_face(0.1 * i - 0.5, 0.2 * i - 1.0, rng);
    EXPECT_EQ(loaded.cluster_of(face), model_->cluster_of(face));
    EXPECT_NEAR(loaded.score(face).strength, model_->score(face).strength, 1e-9);
    const Landmarks a = loaded.moved_landmarks(face, 0.7), b = model_->moved_landmarks(face, 0.7);
    for (int p = 0; p < kLandmarkCount; ++p) EXPECT_NEAR(cv::norm(a[p] - b[p]), 0.0, 1e-3);
  }
  fs::remove(file);
}

TEST(FaceModelFile, BadFilesNameTheFileAndField) {
  const fs::path dir = fs::temp_directory_path() / ("emotune_face_bad_" + std::to_string(::getpid()));
  fs::create_directories(dir);
  const fs::path wrong = dir / "ranker.yml";
  LinearRanker r;
  r.weights = Vector::Ones(98);
  save_ranker(wrong.string(), r);
  try {
    load_face_model(wrong.string());
    FAIL() << "a ranker file loaded as a face model";
  } catch (const ModelFormatError& e) {
    EXPECT_NE(std::string(e.what()).find("ranker.yml"), std::string::npos) << e.what();
  }
  const fs::path missing = dir / "none.yml";
  EXPECT_THROW(load_face_model(missing.string()), ModelFormatError);
  const fs::path truncated = dir / "truncated.yml";
  std::ofstream(truncated) << "%YAML:1.0\n---\nformat: emotune-face-model\nversion: 1\nattribute: happiness\n";
  EXPECT_THROW(load_face_model(truncated.string()), ModelFormatError);
  fs::remove_all(dir);
}

TEST(FaceModelTraining, ClustersAloneAndSharedRankerBothTrain) {
  const SyntheticData data = synthetic_data(150, 11);
  FaceModelTrainer alone = small_trainer();
  alone.cluster_prior = 0.0;
  FaceModelTrainer shared = small_trainer();
  shared.cluster_prior = std::numeric_limits<double>::infinity();
  const FaceModel a = alone.train(data.data), s = shared.train(data.data);
  ASSERT_EQ(s.models.size(), 3u);
  // with an infinite prior every cluster keeps the direction of the ranker of all faces
  const Vector d0 = s.models[0].ranker.weights.normalized(), d1 = s.models[1].ranker.weights.normalized();
  EXPECT_NEAR(d0.dot(d1), 1.0, 1e-9);
  EXPECT_LT(a.models[0].ranker.weights.normalized().dot(a.models[1].ranker.weights.normalized()), 1.0 - 1e-6);
}

TEST(FaceModelTraining, StatisticsOverAllFacesKeepClusterDifferences) {
  const SyntheticData data = synthetic_data(150, 17);
  FaceModelTrainer all = small_trainer();
  all.cluster_statistics = false;
  const FaceModel m = all.train(data.data);
  // each cluster's ranker standardized over all 150 training faces
  for (const auto& c : m.models) {
    const Vector s = data.data.features * c.ranker.weights;
    EXPECT_NEAR(c.ranker.score_mean, s.mean(), 1e-9);
  }
}

TEST(FaceModelTraining, NoPairsIsAnError) {
  std::vector<double> smile;
  const LandmarkCache cache = test::synthetic_cache(20, smile);
  const FaceDataset unlabelled = make_face_dataset(cache, {}, {});
  EXPECT_EQ(unlabelled.size(), 0);
  std::unordered_map<std::string, double> same;
  for (const auto& f : cache.files) same[f] = 1.0;
  EXPECT_THROW(small_trainer().train(make_face_dataset(cache, same, {})), InvalidArgument);
}

TEST(FaceModelTraining, RidgeBaselineRecoversALinearTarget) {
  std::mt19937_64 rng(2);
  std::normal_distribution<double> g(0.0, 1.0);
  Matrix X(200, 5);
  for (int i = 0; i < X.rows(); ++i)
    for (int j = 0; j < 5; ++j) X(i, j) = 10.0 * j + g(rng);
  const Vector w = (Vector(5) << 1, -2, 0.5, 0, 3).finished();
  const Vector y = (X * w).array() + 4.0;
  const RidgeScorer r = fit_ridge(X, y, 1e-6);
  EXPECT_LT((r.weights - w).cwiseAbs().maxCoeff(), 1e-4);
  EXPECT_NEAR(r.score(X.row(0).transpose()), y[0], 1e-4);
}

TEST(FaceModelEvaluation, ReportsEveryFractionAndCluster) {
  const SyntheticData data = synthetic_data(200, 13);
  FaceEvaluationSettings settings;
  settings.repeats = 1;
  settings.fractions = {0.3, 0.9};
  const FaceEvaluation e = evaluate_face_model(data.data, small_trainer(), settings);
  ASSERT_EQ(e.image_split.size(), 2u);
  ASSERT_EQ(e.identity_split.size(), 2u);
  for (const auto& row : e.identity_split) {
    EXPECT_GT(row.model.attribute_05, 0.9);
    EXPECT_GT(row.baseline.attribute_05, 0.9);
    EXPECT_TRUE(std::isnan(row.model.expression));  // no expression labels
    EXPECT_EQ(row.per_cluster.size(), 3u);
    EXPECT_GT(row.model.attribute_05_pairs, 0u);
  }
}

}  // namespace
}  // namespace emotune
