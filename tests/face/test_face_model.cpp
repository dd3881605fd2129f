#include <gtest/gtest.h>

#include <cstring>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <random>
#include <thread>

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
  t.appearance_components = 0;  // synthetic landmarks come without pictures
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
  EXPECT_THROW(small_trainer().train(make_face_dataset(cache, same, {})), emotune::InvalidArgument);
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

// --- appearance models: the smile is only in the pixels (teeth), not in the landmarks ---

struct TeethData {
  LandmarkCache cache;
  FaceDataset data;
  std::vector<double> teeth;
};

TeethData teeth_data(int n, std::uint64_t seed) {
  TeethData t;
  t.cache = test::teeth_cache(n, t.teeth, seed);
  std::unordered_map<std::string, double> attribute;
  for (int i = 0; i < n; ++i) attribute[t.cache.files[i]] = t.teeth[i];
  t.data = make_face_dataset(t.cache, attribute, {});
  return t;
}

class AppearanceModelTest : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    train_ = new TeethData(teeth_data(150, 21));
    FaceModelTrainer t = small_trainer();
    t.appearance_components = 6;
    model_ = new FaceModel(t.train(train_->data));
  }
  static void TearDownTestSuite() {
    delete model_;
    delete train_;
  }
  // The pictures of the faces of `d`.
  static std::vector<cv::Mat> pictures(const TeethData& d) {
    std::vector<cv::Mat> out;
    for (std::size_t i = 0; i < d.cache.records.size(); ++i)
      out.push_back(test::synthetic_face_image(d.cache.records[i].landmarks, d.teeth[i]));
    return out;
  }
  static TeethData* train_;
  static FaceModel* model_;
};
TeethData* AppearanceModelTest::train_ = nullptr;
FaceModel* AppearanceModelTest::model_ = nullptr;

TEST_F(AppearanceModelTest, RanksWhatOnlyThePixelsShow) {
  ASSERT_TRUE(model_->uses_appearance());
  ASSERT_EQ(train_->data.mouths.rows(), 150);
  const TeethData held_out = teeth_data(90, 22);
  const std::vector<cv::Mat> images = pictures(held_out);
  Vector strength(90);
  for (int i = 0; i < 90; ++i) strength[i] = model_->score(images[i], held_out.cache.records[i].landmarks).strength;
  const PairSet pairs = pairs_from_scores(held_out.teeth, 0.2, 0.0, {1.0, 0, 1, false});
  EXPECT_GT(pairwise_accuracy(strength, pairs.ordered), 0.9);
  // landmarks alone cannot: a geometry-only model on the same faces is near chance
  const FaceModel geometry = small_trainer().train(train_->data);
  Vector g(90);
  for (int i = 0; i < 90; ++i) g[i] = geometry.score(held_out.cache.records[i].landmarks).strength;
  EXPECT_LT(pairwise_accuracy(g, pairs.ordered), 0.75);
}

TEST_F(AppearanceModelTest, NeedsThePixels) {
  std::mt19937_64 rng(1);
  const Landmarks face = test::synthetic_face(0.0, 0.0, rng);
  EXPECT_THROW(model_->score(face), std::logic_error);
  EXPECT_THROW(model_->moved_landmarks(face, 1.0), std::logic_error);
  const cv::Mat image = test::synthetic_face_image(face, 0.5);
  const FaceScore s = model_->score(image, face);
  cv::Mat colour;
  cv::cvtColor(image, colour, cv::COLOR_GRAY2BGR);
  EXPECT_NEAR(model_->score(colour, face).strength, s.strength, 0.05);
  // the edit still moves the geometry, from the stored score
  const Landmarks moved = model_->moved_landmarks(face, s, 1.0);
  EXPECT_TRUE(std::all_of(moved.begin(), moved.end(), [](const cv::Point2f& p) { return std::isfinite(p.x) && std::isfinite(p.y); }));
  EXPECT_EQ(model_->moved_landmarks(face, s, 0.0), face);
}

TEST_F(AppearanceModelTest, HugeOrNonFiniteChangesAreErrorsNotNaNLandmarks) {
  std::mt19937_64 rng(2);
  const Landmarks face = test::synthetic_face(0.0, 0.0, rng);
  const FaceScore s = model_->score(test::synthetic_face_image(face, 0.5), face);
  EXPECT_THROW(model_->moved_landmarks(face, s, std::numeric_limits<double>::quiet_NaN()), emotune::InvalidArgument);
  EXPECT_THROW(model_->moved_landmarks(face, s, 1e300), emotune::InvalidArgument);
  FaceScore bad = s;
  bad.score = std::numeric_limits<double>::infinity();
  EXPECT_THROW(model_->moved_landmarks(face, bad, 1.0), emotune::InvalidArgument);
  // a black picture still scores (a flat mouth crop describes as zeros)
  EXPECT_TRUE(std::isfinite(model_->score(cv::Mat(250, 250, CV_8UC1, cv::Scalar(0)), face).strength));
}

TEST_F(AppearanceModelTest, ScoresTheSameFromManyThreads) {
  const TeethData faces = teeth_data(24, 23);
  const std::vector<cv::Mat> images = pictures(faces);
  std::vector<double> serial;
  for (std::size_t i = 0; i < images.size(); ++i) serial.push_back(model_->score(images[i], faces.cache.records[i].landmarks).score);
  const FaceModel copy = *model_;  // copies share nothing mutable either
  std::vector<std::thread> threads;
  std::vector<int> mismatches(4, 0);
  for (int t = 0; t < 4; ++t)
    threads.emplace_back([&, t] {
      const FaceModel& m = t % 2 ? copy : *model_;
      for (int round = 0; round < 20; ++round)
        for (std::size_t i = 0; i < images.size(); ++i)
          mismatches[t] += m.score(images[i], faces.cache.records[i].landmarks).score != serial[i];
    });
  for (auto& th : threads) th.join();
  for (int t = 0; t < 4; ++t) EXPECT_EQ(mismatches[t], 0) << "thread " << t;
}

TEST_F(AppearanceModelTest, LearnsHowTheMouthsShadingChanges) {
  // The synthetic smiles differ in the teeth's brightness between the lips alone.
  const MouthTexture& texture = model_->texture;
  ASSERT_FALSE(texture.empty());
  const cv::Point2f between_lips = 0.5f * (texture.mean_shape[18] + texture.mean_shape[21]);  // iBUG 62 and 66
  EXPECT_GT(texture.change.at<float>(cv::Point(between_lips)), 0.1f);
  double border = 0;
  for (int x = 0; x < texture.change.cols; ++x) border = std::max(border, std::abs(double(texture.change.at<float>(0, x))));
  EXPECT_EQ(border, 0.0);  // feathered to nothing at the crop's edge: no seam

  // Applied to held-out faces, it raises their scores; elsewhere it leaves the pixels alone.
  const TeethData held_out = teeth_data(20, 24);
  const std::vector<cv::Mat> images = pictures(held_out);
  int raised = 0;
  for (std::size_t i = 0; i < images.size(); ++i) {
    const Landmarks& face = held_out.cache.records[i].landmarks;
    cv::Mat shaded = images[i].clone();
    const cv::Rect region(0, 0, shaded.cols, 200);  // the face, not the bottom rows
    texture.apply(shaded, face, 1.0, patch_contrast(mouth_patch(images[i], face)), region);
    raised += model_->score(shaded, face).strength > model_->score(images[i], face).strength;
    const cv::Rect outside(0, region.height, shaded.cols, shaded.rows - region.height);
    EXPECT_EQ(cv::norm(shaded(outside), images[i](outside), cv::NORM_INF), 0.0) << i;
    cv::Mat unchanged = images[i].clone();
    texture.apply(unchanged, face, 0.0, 30.0, cv::Rect(0, 0, unchanged.cols, unchanged.rows));
    EXPECT_EQ(cv::norm(unchanged, images[i], cv::NORM_INF), 0.0) << i;
  }
  EXPECT_GE(raised, 18);
}

TEST_F(AppearanceModelTest, BrighteningKeepsBlackBlackAndMovesMidGreyMost) {
  // Three flat pictures of one face: an open mouth's dark cavity must not turn grey, white
  // teeth must not blow out, and mid-grey (lips, skin) takes the change.
  const MouthTexture& texture = model_->texture;
  ASSERT_FALSE(texture.empty());
  std::mt19937_64 rng(5);
  const Landmarks face = test::synthetic_face(0.0, 0.0, rng);
  const cv::Point2f between = 0.5f * (face[62] + face[66]);
  double change[3];
  const int greys[3] = {0, 128, 250};
  for (int k = 0; k < 3; ++k) {
    cv::Mat flat(250, 250, CV_8UC1, cv::Scalar(greys[k]));
    texture.apply(flat, face, 2.0, 30.0, cv::Rect(0, 0, flat.cols, flat.rows));
    change[k] = flat.at<std::uint8_t>(cv::Point(between)) - greys[k];
  }
  EXPECT_EQ(change[0], 0.0);          // black stays black
  EXPECT_GT(change[1], 2.0);          // mid-grey brightens between the lips
  EXPECT_LT(change[2], change[1] / 4);  // near-white moves far less than mid-grey
  EXPECT_GE(change[2], 0.0);
}

TEST_F(AppearanceModelTest, ColourKeepsItsChromaAndTheGreyOfEachChannelMovedAlone) {
  // Tinted teeth brightened must keep their tint (every channel shifts alike), and their grey
  // level changes as much as moving each channel on its own would change it (what the
  // detector reads). Flat pictures: each is as bright as its own mean, and little saturated,
  // so the colour and the grey ones count as teeth alike.
  const MouthTexture& texture = model_->texture;
  ASSERT_FALSE(texture.empty());
  std::mt19937_64 rng(5);
  const Landmarks face = test::synthetic_face(0.0, 0.0, rng);
  const cv::Point between(0.5f * (face[62] + face[66]));
  const cv::Vec3b teeth(170, 190, 205);  // B, G, R: yellowish teeth
  cv::Mat colour(250, 250, CV_8UC3, cv::Scalar(teeth[0], teeth[1], teeth[2]));
  texture.apply(colour, face, 2.0, 30.0, cv::Rect(0, 0, colour.cols, colour.rows));
  const cv::Vec3b after = colour.at<cv::Vec3b>(between);
  const int shift = after[2] - teeth[2];
  EXPECT_GT(shift, 2);
  for (int c = 0; c < 2; ++c) EXPECT_NEAR(after[c] - teeth[c], shift, 1) << "channel " << c;
  double expected_grey = 0;  // each channel moved alone, as a grey picture of its level
  const double weights[3] = {0.114, 0.587, 0.299};
  for (int c = 0; c < 3; ++c) {
    cv::Mat flat(250, 250, CV_8UC1, cv::Scalar(teeth[c]));
    texture.apply(flat, face, 2.0, 30.0, cv::Rect(0, 0, flat.cols, flat.rows));
    expected_grey += weights[c] * (flat.at<std::uint8_t>(between) - teeth[c]);
  }
  EXPECT_NEAR(shift, expected_grey, 1.0);
}

namespace {
// A colour picture of `face` with its mouth open (inner lips 10 px apart): skin, red lips,
// and `inside` between the inner lips (teeth, or lips stretched there by a warp); with the
// opening's core (3 px in from the inner lips) and the lips (2 px away from the opening).
struct MouthPicture {
  cv::Mat pixels, core, lips;
};

MouthPicture open_mouth_picture(Landmarks& face, const cv::Scalar& inside) {
  float middle = 0;
  for (int i = 60; i <= 67; ++i) middle += face[i].y / 8;
  for (int i : {61, 62, 63}) face[i].y = middle - 5;
  for (int i : {65, 66, 67}) face[i].y = middle + 5;
  for (int i : {50, 51, 52}) face[i].y = std::min(face[i].y, middle - 9);
  for (int i : {56, 57, 58}) face[i].y = std::max(face[i].y, middle + 9);
  const auto filled = [&](int first, int last, cv::Mat& image, const cv::Scalar& value) {
    std::vector<cv::Point> p;
    for (int i = first; i <= last; ++i) p.emplace_back(cvRound(face[i].x), cvRound(face[i].y));
    cv::fillPoly(image, std::vector<std::vector<cv::Point>>{p}, value);
  };
  MouthPicture m;
  m.pixels = cv::Mat(250, 250, CV_8UC3, cv::Scalar(110, 140, 190));  // B, G, R
  filled(48, 59, m.pixels, cv::Scalar(90, 80, 170));
  filled(60, 67, m.pixels, inside);
  cv::Mat opening = cv::Mat::zeros(m.pixels.size(), CV_8U);
  filled(60, 67, opening, cv::Scalar(255));
  cv::erode(opening, m.core, cv::Mat(), cv::Point(-1, -1), 3);
  m.lips = cv::Mat::zeros(m.pixels.size(), CV_8U);
  filled(48, 59, m.lips, cv::Scalar(255));
  cv::dilate(opening, opening, cv::Mat(), cv::Point(-1, -1), 2);
  m.lips &= ~opening;
  return m;
}

// A face without a smile or a turn (the fixed seed of the tests above).
Landmarks plain_face() {
  std::mt19937_64 rng(5);
  return test::synthetic_face(0.0, 0.0, rng);
}

// The picture shaded for `strength` (contrast 30, the whole picture).
cv::Mat shaded(const MouthTexture& texture, const cv::Mat& picture, const Landmarks& face, double strength) {
  cv::Mat edited = picture.clone();
  texture.apply(edited, face, strength, 30.0, cv::Rect(0, 0, edited.cols, edited.rows));
  return edited;
}

// The largest and smallest grey change (BT.601, 8-bit levels) inside `mask`.
std::pair<double, double> grey_change_range(const cv::Mat& before, const cv::Mat& after, const cv::Mat& mask) {
  cv::Mat grey_before, grey_after, change;
  cv::cvtColor(before, grey_before, cv::COLOR_BGR2GRAY);
  cv::cvtColor(after, grey_after, cv::COLOR_BGR2GRAY);
  cv::subtract(grey_after, grey_before, change, cv::noArray(), CV_32F);
  double least = 0, most = 0;
  cv::minMaxLoc(change, &least, &most, nullptr, nullptr, mask);
  return {least, most};
}
}  // namespace

TEST_F(AppearanceModelTest, LessHappyDoesNotDarkenTeeth) {
  // A less happy mouth shows fewer teeth (the geometry closes the lips over them), not
  // darker ones; what is not teeth between the lips (here red lips) still darkens.
  const MouthTexture& texture = model_->texture;
  ASSERT_FALSE(texture.empty());
  Landmarks face = plain_face();
  const MouthPicture teeth = open_mouth_picture(face, cv::Scalar(215, 225, 230));
  ASSERT_GT(cv::countNonZero(teeth.core), 40);
  const cv::Mat edited = shaded(texture, teeth.pixels, face, -2.0);
  EXPECT_GE(grey_change_range(teeth.pixels, edited, teeth.core).first, -2.0);  // at most 2 levels darker
  EXPECT_GT(cv::norm(edited, teeth.pixels, cv::NORM_INF), 2.0);  // the rest of the texture still acts

  const MouthPicture lips = open_mouth_picture(face, cv::Scalar(90, 80, 170));
  EXPECT_LT(grey_change_range(lips.pixels, shaded(texture, lips.pixels, face, -2.0), lips.core).first, -4.0);
}

TEST_F(AppearanceModelTest, HappierBrightensTeethButNoPatchWhereThereAreNone) {
  // Lips a warp stretched into the opening must not turn into a flat pale patch at D > 0:
  // they stay about as bright as the lips around; teeth there brighten.
  const MouthTexture& texture = model_->texture;
  ASSERT_FALSE(texture.empty());
  Landmarks face = plain_face();
  const MouthPicture lips = open_mouth_picture(face, cv::Scalar(90, 80, 170));
  const cv::Mat edited = shaded(texture, lips.pixels, face, 2.0);
  const double in_opening = grey_change_range(lips.pixels, edited, lips.core).second;
  const double on_lips = grey_change_range(lips.pixels, edited, lips.lips).second;
  EXPECT_GT(on_lips, 2.0);                // the lips themselves still brighten
  EXPECT_LE(in_opening, on_lips + 2.0);  // no patch brighter than them

  const MouthPicture teeth = open_mouth_picture(face, cv::Scalar(175, 185, 190));
  EXPECT_GT(grey_change_range(teeth.pixels, shaded(texture, teeth.pixels, face, 2.0), teeth.core).first, 4.0);
}

TEST_F(AppearanceModelTest, TheTextureRoundTripsAndVersionTwoFilesLoadWithoutIt) {
  const fs::path dir = fs::temp_directory_path() / ("emotune_face_texture_" + std::to_string(::getpid()));
  fs::create_directories(dir);
  const fs::path file = dir / "model.yml", v2 = dir / "model_v2.yml";
  save_face_model(file.string(), *model_);
  const FaceModel loaded = load_face_model(file.string());
  ASSERT_FALSE(loaded.texture.empty());
  EXPECT_LT(cv::norm(loaded.texture.change, model_->texture.change, cv::NORM_INF), 1e-6);
  EXPECT_EQ(loaded.texture.mean_shape, model_->texture.mean_shape);

  // A version-2 file has no texture: it loads as a model whose edits change the geometry only.
  std::ifstream in(file);
  std::string text((std::istreambuf_iterator<char>(in)), {});
  const auto version = text.find("version: 3\n"), texture = text.find("has_texture:");
  ASSERT_NE(version, std::string::npos);
  ASSERT_NE(texture, std::string::npos);
  text = text.substr(0, texture) + "end_of_model: 1\n";
  text.replace(version, 11, "version: 2\n");
  std::ofstream(v2) << text;
  const FaceModel old = load_face_model(v2.string());
  EXPECT_TRUE(old.texture.empty());
  EXPECT_TRUE(old.uses_appearance());
  fs::remove_all(dir);
}

// The text of `model` saved as YAML.
std::string model_text(const FaceModel& model) {
  const fs::path file = fs::temp_directory_path() / ("emotune_face_text_" + std::to_string(::getpid()) + ".yml");
  save_face_model(file.string(), model);
  std::ifstream in(file);
  std::string text((std::istreambuf_iterator<char>(in)), {});
  fs::remove(file);
  return text;
}

// Expects parse_face_model to refuse `text` with an error naming `field` and `problem`.
void expect_face_model_refused(const std::string& text, const std::string& field, const std::string& problem) {
  try {
    parse_face_model(text, "edited.yml");
    ADD_FAILURE() << "accepted a face model with a bad " << field;
  } catch (const ModelFormatError& e) {
    EXPECT_EQ(e.file(), "edited.yml");
    EXPECT_NE(e.field().find(field), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find(problem), std::string::npos) << e.what();
  }
}

// A file OpenCV's parser gives up on with a standard exception (std::length_error) is a
// bad model file like any other.
TEST(FaceModelFile, AStringTheParserCannotHoldIsRefused) {
  std::ifstream in(emotune::test::fixture("face/unreadable_string.yml"), std::ios::binary);
  const std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  ASSERT_FALSE(text.empty());
  try {
    parse_face_model(text, "edited.yml");
    ADD_FAILURE() << "accepted an unreadable face model";
  } catch (const ModelFormatError& e) {
    EXPECT_EQ(e.file(), "edited.yml");
    EXPECT_NE(std::string(e.what()).find("not a readable model file"), std::string::npos) << e.what();
  }
}

TEST_F(AppearanceModelTest, ParsesFromMemoryAndRefusesTextureValuesBeyondFloatAndNegativeCounts) {
  const std::string text = model_text(*model_);
  const FaceModel parsed = parse_face_model(text, "memory.yml");
  EXPECT_EQ(parsed.texture.mean_shape, model_->texture.mean_shape);
  EXPECT_EQ(parsed.models.size(), model_->models.size());

  // 1e300 is a finite double but an infinite float: the texture would add infinities.
  for (const char* matrix : {"change:", "mean_shape:"}) {
    std::string broken = text;
    const auto data = broken.find('[', broken.find("data:", broken.find(matrix, broken.find("texture:"))));
    ASSERT_NE(data, std::string::npos);
    broken.replace(data + 1, broken.find(',', data) - data - 1, " 1e300");
    expect_face_model_refused(broken, std::string("texture.") + std::string(matrix).substr(0, std::strlen(matrix) - 1),
                              "beyond float range");
  }
  std::string negative = text;
  const auto faces = negative.find("training_faces: ");
  ASSERT_NE(faces, std::string::npos);
  negative.insert(faces + 16, "-");
  expect_face_model_refused(negative, "models[0].training_faces", "must not be negative");
}

TEST_F(AppearanceModelTest, SavesLoadsAndReadsVersionOneFilesAsGeometryOnly) {
  const fs::path dir = fs::temp_directory_path() / ("emotune_face_appearance_" + std::to_string(::getpid()));
  fs::create_directories(dir);
  const fs::path file = dir / "appearance.yml";
  save_face_model(file.string(), *model_);
  const FaceModel loaded = load_face_model(file.string());
  ASSERT_TRUE(loaded.uses_appearance());
  EXPECT_EQ(loaded.appearance.output_dimension(), 6);
  const std::vector<cv::Mat> images = pictures(*train_);
  for (int i = 0; i < 10; ++i) {
    const Landmarks& face = train_->cache.records[i].landmarks;
    EXPECT_NEAR(loaded.score(images[i], face).strength, model_->score(images[i], face).strength, 1e-9);
  }

  // A version-1 file is a geometry-only model without the appearance_components field.
  const fs::path v2 = dir / "geometry.yml", v1 = dir / "geometry_v1.yml";
  const FaceModel geometry = small_trainer().train(train_->data);
  save_face_model(v2.string(), geometry);
  std::ifstream in(v2);
  std::string text((std::istreambuf_iterator<char>(in)), {});
  for (const std::string from : {"version: 3\n", "appearance_components: 0\n"}) {
    const auto at = text.find(from);
    ASSERT_NE(at, std::string::npos) << from;
    text.replace(at, from.size(), from[0] == 'v' ? "version: 1\n" : "");
  }
  std::ofstream(v1) << text;
  const FaceModel old = load_face_model(v1.string());
  EXPECT_FALSE(old.uses_appearance());
  const Landmarks& face = train_->cache.records[0].landmarks;
  EXPECT_NEAR(old.score(face).strength, geometry.score(face).strength, 1e-9);

  // an appearance part made for another descriptor layout is refused, naming the field
  std::ifstream in2(file);
  std::string other((std::istreambuf_iterator<char>(in2)), {});
  const auto at = other.find("HOG 8px");
  ASSERT_NE(at, std::string::npos);
  other.replace(at, 7, "HOG 6px");
  std::ofstream(dir / "other.yml") << other;
  try {
    load_face_model((dir / "other.yml").string());
    FAIL() << "a model for another mouth layout loaded";
  } catch (const ModelFormatError& e) {
    EXPECT_NE(std::string(e.what()).find("appearance_layout"), std::string::npos) << e.what();
  }
  fs::remove_all(dir);
}

TEST(FaceModelTraining, AppearanceWithoutMouthCropsIsAnError) {
  const SyntheticData data = synthetic_data(60, 5);
  EXPECT_EQ(data.data.mouths.rows(), 0);
  FaceModelTrainer t = small_trainer();
  t.appearance_components = 4;
  EXPECT_THROW(t.train(data.data), emotune::InvalidArgument);
}

}  // namespace
}  // namespace emotune
