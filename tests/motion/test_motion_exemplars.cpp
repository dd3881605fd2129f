// The exemplar layer: the metric medoid, registered blends that are the takes themselves
// at their strengths, move monotonically between them and outrun neither; a model's
// exemplars through its file, an older file without them.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <iterator>

#include "emotune/core/model_io.h"
#include "emotune/motion/motion_decoder.h"
#include "emotune/motion/motion_exemplars.h"
#include "emotune/motion/motion_model_io.h"
#include "emotune/motion/motion_response.h"
#include "emotune/motion/motion_training.h"
#include "synthetic_motion.h"

using namespace emotune::motion;

namespace {

// `per_level` synthetic walks per energy level (exhausted, normal, active), of different lengths.
std::vector<Take> walks(int per_level) {
  static const char* styles[] = {"exhausted", "normal", "active"};
  std::vector<Take> takes;
  for (int level = 0; level < 3; ++level)
    for (int i = 0; i < per_level; ++i) {
      const auto bvh = emotune::test::synthetic_walk(level, 31 * level + i, 60 + 7 * i);
      takes.push_back(make_take("walk" + std::to_string(level) + "_" + std::to_string(i), {"walk", styles[level]},
                                motion_from_bvh(bvh), rotation_channel_statistics(bvh.skeleton, bvh.channels)));
    }
  return takes;
}

double hand_speed(const Matrix& metres, const Skeleton& skeleton) {
  Motion m;
  m.skeleton = skeleton;
  m.positions = metres;
  m.metres_per_unit = 1.0;
  return motion_metrics(m).group_speed(JointGroup::Hands);
}

MotionExemplars exemplars_of(const std::vector<Take>& takes) {
  std::vector<int> all(takes.size()), levels;
  Vector strengths(static_cast<Eigen::Index>(takes.size()));
  for (std::size_t i = 0; i < takes.size(); ++i) {
    all[i] = static_cast<int>(i);
    levels.push_back(find_emotion_scale("energy")->level(takes[i].style));
    strengths[static_cast<Eigen::Index>(i)] = levels.back() - 1.0 + 0.01 * static_cast<double>(i % 3);
  }
  return motion_exemplars(takes, all, strengths, levels, moving_root(takes[0].motion));
}

}  // namespace

TEST(MotionExemplars, TheMetricMedoidIsTheMotionNearestTheMeans) {
  std::vector<MotionMetrics> metrics(3);
  const double hands[] = {1.0, 2.0, 10.0};  // mean 4.33: log ratios -1.47, -0.77, +0.84
  for (int i = 0; i < 3; ++i) {
    for (double& s : metrics[i].speed) s = 1.0;
    metrics[i].speed[0] = hands[i];
    metrics[i].duration = 2.0;
    metrics[i].hand_cycles = 3.0;
  }
  EXPECT_EQ(metric_medoid(metrics), 1u);
  metrics[1].speed[0] = 10.0, metrics[2].speed[0] = 2.0;
  EXPECT_EQ(metric_medoid(metrics), 2u);
  metrics[0].hand_cycles = NAN;  // a quantity one motion lacks is left out
  EXPECT_EQ(metric_medoid(metrics), 2u);
  EXPECT_THROW(metric_medoid({}), emotune::InvalidArgument);
}

TEST(MotionExemplars, OneTakePerClassIsItsOwnExemplar) {
  const std::vector<Take> takes = walks(1);
  const MotionExemplars e = exemplars_of(takes);
  ASSERT_EQ(e.takes.size(), 3u);
  ASSERT_EQ(e.registration.size(), 2u);
  for (std::size_t k = 0; k < 3; ++k) {
    EXPECT_NEAR(e.takes[k].strength, static_cast<double>(k) - 1.0 + 0.01 * static_cast<double>(k), 1e-12);
    ASSERT_EQ(e.takes[k].positions.rows(), takes[k].motion.positions.rows());
    EXPECT_LT((e.takes[k].positions - takes[k].motion.positions).cwiseAbs().maxCoeff(), 1e-6) << k;
  }
  for (std::size_t k = 0; k < 2; ++k) {
    EXPECT_EQ(e.registration[k].front(), std::make_pair(0, 0));
    EXPECT_EQ(e.registration[k].back(), std::make_pair(static_cast<int>(e.takes[k].positions.rows()) - 1,
                                                       static_cast<int>(e.takes[k + 1].positions.rows()) - 1));
  }
}

// The exemplar is chosen as it will play: where `finish` makes the class's medoid move
// three times as fast, another of the candidates nearest the means is kept instead, and
// kept as it is (unfinished).
TEST(MotionExemplars, TheExemplarIsChosenAsItWillPlay) {
  const std::vector<Take> takes = walks(4);
  std::vector<int> active;
  std::vector<MotionMetrics> metrics;
  for (std::size_t i = 0; i < takes.size(); ++i)
    if (takes[i].style == "active") active.push_back(static_cast<int>(i)), metrics.push_back(motion_metrics(takes[i].motion));
  const Eigen::Index medoid_frames = takes[active[metric_medoid(metrics)]].motion.positions.rows();
  EXPECT_EQ(exemplars_of(takes).takes[2].positions.rows(), medoid_frames);
  std::vector<int> all(takes.size()), levels;
  Vector strengths(static_cast<Eigen::Index>(takes.size()));
  for (std::size_t i = 0; i < takes.size(); ++i) {
    all[i] = static_cast<int>(i);
    levels.push_back(find_emotion_scale("energy")->level(takes[i].style));
    strengths[static_cast<Eigen::Index>(i)] = levels.back() - 1.0;
  }
  const auto faster_medoid = [&](Matrix& positions) {
    if (positions.rows() != medoid_frames) return;
    for (Eigen::Index f = positions.rows() - 1; f > 0; --f)
      positions.row(f) = positions.row(0) + 3.0 * (positions.row(f) - positions.row(0));
  };
  const MotionExemplars e =
      motion_exemplars(takes, all, strengths, levels, moving_root(takes[0].motion), faster_medoid);
  const Matrix& kept = e.takes[2].positions;
  EXPECT_NE(kept.rows(), medoid_frames);
  bool found = false;
  for (int i : active)
    if (takes[i].motion.positions.rows() == kept.rows()) {
      found = true;
      EXPECT_NEAR(hand_speed(kept, takes[i].motion.skeleton), hand_speed(takes[i].motion.positions, takes[i].motion.skeleton),
                  0.05 * hand_speed(takes[i].motion.positions, takes[i].motion.skeleton));
    }
  EXPECT_TRUE(found);
}

TEST(MotionExemplars, BlendsAreTheTakesAtTheirStrengthsAndMoveMonotonicallyBetween) {
  const std::vector<Take> takes = walks(4);
  const Skeleton& skeleton = takes[0].motion.skeleton;
  const MotionExemplars e = exemplars_of(takes);
  ASSERT_EQ(e.takes.size(), 3u);
  // Each class's exemplar is one of its takes in time (its drift is the class's) and moves
  // its hands as fast as that take within 5 %.
  const char* styles[] = {"exhausted", "normal", "active"};
  for (std::size_t k = 0; k < 3; ++k) {
    bool found = false;
    for (const Take& t : takes)
      if (t.style == styles[k] && t.motion.positions.rows() == e.takes[k].positions.rows()) {
        found = true;
        EXPECT_NEAR(hand_speed(e.takes[k].positions, skeleton), hand_speed(t.motion.positions, skeleton),
                    0.05 * hand_speed(t.motion.positions, skeleton));
      }
    EXPECT_TRUE(found) << k;
  }
  const Exemplar &normal = e.takes[1], &active = e.takes[2];
  EXPECT_EQ(blend_exemplars(e, normal.strength), normal.positions);
  EXPECT_EQ(blend_exemplars(e, active.strength), active.positions);
  EXPECT_EQ(blend_exemplars(e, 5.0), active.positions);  // beyond: the outermost take
  EXPECT_EQ(blend_exemplars(e, -5.0), e.takes[0].positions);
  const double mid = 0.5 * (normal.strength + active.strength);
  const Matrix halfway = blend_exemplars(e, mid);
  EXPECT_NEAR(static_cast<double>(halfway.rows() - 1),
              0.5 * static_cast<double>(normal.positions.rows() + active.positions.rows() - 2), 0.51);
  // The hands speed up from the normal take's to the active one's, and no joint outruns both takes.
  double previous = hand_speed(normal.positions, skeleton);
  const auto peak = [&](const Matrix& x) {
    Motion m;
    m.skeleton = skeleton;
    m.positions = x;
    m.metres_per_unit = 1.0;
    return joint_speeds(m).maxCoeff();
  };
  const double limit = std::max(peak(normal.positions), peak(active.positions));
  for (int step = 1; step <= 10; ++step) {
    const Matrix x = blend_exemplars(e, normal.strength + step / 10.0 * (active.strength - normal.strength));
    const double speed = hand_speed(x, skeleton);
    EXPECT_GE(speed, previous - 1e-9) << step;
    EXPECT_LE(peak(x), 1.02 * limit) << step;
    previous = speed;
  }
  MotionExemplars broken = e;
  broken.registration.pop_back();
  EXPECT_THROW(blend_exemplars(broken, mid), emotune::InvalidArgument);
  EXPECT_THROW(blend_exemplars(MotionExemplars{}, 0.0), emotune::InvalidArgument);
}

TEST(MotionExemplars, PlayedFasterKeepsThePathAndTheEnds) {
  Matrix x(61, 3);
  for (int f = 0; f < 61; ++f) x.row(f) << f, 2.0 * f, 0.0;
  const Matrix fast = played_faster(x, 2.0);
  ASSERT_EQ(fast.rows(), 31);
  EXPECT_EQ(fast.row(0), x.row(0));
  EXPECT_EQ(fast.row(30), x.row(60));
  EXPECT_NEAR(fast(1, 0), 2.0, 1e-12);
  EXPECT_EQ(played_faster(x, 1.0), x);
  EXPECT_EQ(played_faster(x, 0.5).rows(), 121);
}

// A trained model synthesizes its exemplars: at the neutral and strongest classes' mean
// strengths (0 and 1 by the strength units) the drift-corrected takes, bones restored;
// the file keeps them exactly, and a version-7 file (none) synthesizes through the keyframes.
TEST(MotionExemplars, ModelsSynthesizeKeepAndUpgradeThem) {
  const std::vector<Take> takes = walks(4);
  const TrainingResult result = train_motion_models(takes, MotionModelTrainer{});
  ASSERT_EQ(result.models.size(), 1u);
  const MotionModel& model = result.models[0];
  ASSERT_EQ(model.exemplars.takes.size(), 3u);
  EXPECT_LT(model.exemplars.takes[0].strength, 0.0);
  EXPECT_NEAR(model.exemplars.takes[1].strength, 0.0, 1e-9);
  EXPECT_NEAR(model.exemplars.takes[2].strength, 1.0, 1e-9);
  for (double s : {0.0, 1.0}) {
    Motion m = model.synthesize(s);
    m.positions *= m.metres_per_unit;
    const Matrix& take = model.exemplars.takes[s == 0.0 ? 1 : 2].positions;
    ASSERT_EQ(m.positions.rows(), take.rows());
    // the root and the hands are the take's (its bones were restored in training, the
    // feet are planted after)
    EXPECT_LT((m.positions.middleCols<3>(3 * model.root_joint) - take.middleCols<3>(3 * model.root_joint))
                  .cwiseAbs()
                  .maxCoeff(),
              1e-9)
        << s;
    for (int hand : wrist_joints(model.skeleton))
      EXPECT_LT((m.positions.middleCols<3>(3 * hand) - take.middleCols<3>(3 * hand)).cwiseAbs().maxCoeff(), 1e-4) << s;
    const Matrix bones = bone_lengths(m);
    for (int j = 1; j < model.skeleton.joint_count(); ++j)
      if (model.rigid[j]) {
        EXPECT_LT((bones.col(j).array() - model.bone_lengths[j]).abs().maxCoeff(), 1e-9) << j;
      }
  }
  // Beyond the outermost exemplars the tempo plays the take faster, never past the training speed.
  Motion fastest = model.synthesize(1.5);
  fastest.positions *= fastest.metres_per_unit;
  const double active_duration = (model.exemplars.takes[2].positions.rows() - 1) / model.frame_rate;
  EXPECT_LE(fastest.duration(), active_duration);
  EXPECT_LE(joint_speeds(fastest).maxCoeff(), 1.2 * model.max_joint_speed);
  // Below strength 0 the timing is the tempo's from 0: the motion slows as strength falls.
  const StrengthResponse r = strength_response(model);
  EXPECT_GE(r.rho_wrist_speed, 0.9);
  EXPECT_LE(r.rho_duration, -0.9);
  EXPECT_NE(model.beyond_training_note(1.5).find("exemplars' strengths"), std::string::npos);
  EXPECT_EQ(model.beyond_training_note(0.5), "");

  const auto path = std::filesystem::temp_directory_path() / "emotune_exemplar_model.yml";
  save_motion_model(path.string(), model);
  const MotionModel loaded = load_motion_model(path.string());
  ASSERT_EQ(loaded.exemplars.takes.size(), 3u);
  for (std::size_t k = 0; k < 3; ++k) EXPECT_EQ(loaded.exemplars.takes[k].positions, model.exemplars.takes[k].positions);
  EXPECT_EQ(loaded.exemplars.registration, model.exemplars.registration);
  EXPECT_EQ(loaded.synthesize(0.4).positions, model.synthesize(0.4).positions);
  std::string text((std::istreambuf_iterator<char>(std::ifstream(path).rdbuf())), std::istreambuf_iterator<char>());
  ASSERT_NE(text.find("version: 8"), std::string::npos);
  std::string version7 = text;
  version7.replace(version7.find("version: 8"), 10, "version: 7");
  const MotionModel old = parse_motion_model(version7, "old.yml");
  EXPECT_TRUE(old.exemplars.empty());
  MotionModel keyframes = model;
  keyframes.exemplars = {};
  EXPECT_EQ(old.synthesize(0.4).positions, keyframes.synthesize(0.4).positions);
  // A registration that skips frames is refused, naming the field.
  const std::size_t at = text.find("exemplar_registration");
  ASSERT_NE(at, std::string::npos);
  std::string broken = text;
  const std::size_t list = broken.find("first: [ 0, ", at);
  ASSERT_NE(list, std::string::npos);
  broken.replace(list, 12, "first: [ 0, 5, ");
  try {
    parse_motion_model(broken, "edited.yml");
    ADD_FAILURE() << "accepted a broken registration";
  } catch (const emotune::ModelFormatError& e) {
    EXPECT_EQ(e.file(), "edited.yml");
    EXPECT_NE(std::string(e.what()).find("exemplar_registration"), std::string::npos) << e.what();
  }
  std::filesystem::remove(path);
}
