#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <numeric>

#include "emotune/core/model_io.h"
#include "emotune/motion/motion_model_io.h"
#include "emotune/motion/keyframe_registration.h"
#include "emotune/motion/motion_decoder.h"
#include "emotune/motion/motion_evaluation.h"
#include "emotune/motion/motion_library.h"
#include "emotune/motion/motion_training.h"
#include "synthetic_motion.h"

using namespace emotune::motion;

namespace {

// 8 takes per energy level of one synthetic action, plus 8 per level of a second one.
std::vector<Take> synthetic_takes() {
  static const char* styles[] = {"exhausted", "normal", "active"};
  std::vector<Take> takes;
  for (const char* action : {"walk", "stroll"})
    for (int level = 0; level < 3; ++level)
      for (int i = 0; i < 8; ++i) {
        const auto bvh = emotune::test::synthetic_walk(level, 100 * level + i + (action[0] == 's' ? 7 : 0), 60 + 5 * i);
        takes.push_back(make_take(std::string(action) + std::to_string(level) + "_" + std::to_string(i), {action, styles[level]},
                                  motion_from_bvh(bvh), rotation_channel_statistics(bvh.skeleton, bvh.channels)));
      }
  return takes;
}

const std::vector<Take>& takes() {
  static const std::vector<Take> t = synthetic_takes();
  return t;
}

}  // namespace

TEST(MotionModel, TrainsOrderedStrengthsAndSynthesizes) {
  const TrainingResult result = train_motion_models(takes(), MotionModelTrainer{});
  ASSERT_EQ(result.models.size(), 2u);
  ASSERT_EQ(result.choices.size(), 1u);
  EXPECT_EQ(result.choices[0].emotion, "energy");
  EXPECT_EQ(result.choices[0].measured_actions, 2);
  const MotionModel& model = result.models[1].action == "walk" ? result.models[1] : result.models[0];
  EXPECT_EQ(model.action, "walk");
  EXPECT_EQ(model.ranker_scope, result.choices[0].scope);
  // Class strengths in order, 0 and 1 on the neutral and strongest means.
  double sum[3] = {0, 0, 0};
  for (const auto& t : takes())
    if (t.action == "walk") sum[find_emotion_scale("energy")->level(t.style)] += model.strength(t.motion) / 8;
  EXPECT_LT(sum[0], sum[1]);
  EXPECT_NEAR(sum[1], 0.0, 1e-6);
  EXPECT_NEAR(sum[2], 1.0, 1e-6);

  const Motion slow = model.synthesize(-0.5), fast = model.synthesize(1.5);
  EXPECT_TRUE(slow.positions.allFinite());
  EXPECT_DOUBLE_EQ(fast.frame_rate, 30.0);
  EXPECT_DOUBLE_EQ(fast.metres_per_unit, 0.01);
  EXPECT_EQ(fast.skeleton.joint_count(), 11);
  // More energy: the hips cover more ground per second.
  const auto hips_speed = [](const Motion& m) { return joint_speeds(m).col(0).mean(); };
  EXPECT_GT(hips_speed(fast), hips_speed(slow) * 1.3);
  const StrengthResponse r = strength_response(model);
  EXPECT_TRUE(r.finite);
  EXPECT_LT(r.worst_bone_error, 0.01);
  EXPECT_GT(r.rho_wrist_speed, 0.8);
  EXPECT_THROW(model.synthesize(1.6), std::out_of_range);
  EXPECT_THROW(model.synthesize(-0.51), std::out_of_range);
  EXPECT_THROW(model.synthesize(std::nan("")), std::out_of_range);
}

TEST(MotionModel, SavesLoadsAndRefusesBrokenFiles) {
  const TrainingResult result = train_motion_models(takes(), MotionModelTrainer{});
  const auto dir = std::filesystem::temp_directory_path() / "emotune_motion_models";
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  for (const auto& m : result.models) save_motion_model((dir / (m.emotion + "_" + m.action + ".yml")).string(), m);
  const MotionLibrary library = MotionLibrary::load(dir.string());
  ASSERT_EQ(library.models().size(), 2u);
  EXPECT_EQ(library.actions(), (std::vector<std::string>{"stroll", "walk"}));
  EXPECT_TRUE(library.has("walk", "energy"));
  EXPECT_THROW(library.model("walk", "anger"), emotune::InvalidArgument);
  const MotionModel& original = result.models[0];
  const Motion a = original.synthesize(0.7);
  const Motion b = library.synthesize(original.action, "energy", 0.7);
  ASSERT_EQ(a.frame_count(), b.frame_count());
  EXPECT_LT((a.positions - b.positions).cwiseAbs().maxCoeff(), 1e-6);

  // A truncated copy names the file and the problem.
  const std::string good = library.models()[0].file;
  std::string text((std::istreambuf_iterator<char>(std::ifstream(good).rdbuf())), std::istreambuf_iterator<char>());
  const std::string bad = (dir / "broken.yml").string();
  std::ofstream(bad) << text.substr(0, text.size() / 2);
  try {
    load_motion_model(bad);
    FAIL();
  } catch (const emotune::ModelFormatError& e) {
    EXPECT_EQ(e.file(), bad);
  }
  // A bad file stops only what needs it: models are read when asked for. broken.yml's head
  // is intact (listed, first by name for its action), a file that is no model is listed
  // as unreadable, and the other action still synthesizes.
  std::ofstream(dir / "garbage.yml") << "not: [a model";
  const MotionLibrary with_bad = MotionLibrary::load(dir.string());
  EXPECT_EQ(with_bad.models().size(), 3u);
  ASSERT_EQ(with_bad.unreadable().size(), 1u);
  EXPECT_EQ(with_bad.unreadable()[0].file, (dir / "garbage.yml").string());
  EXPECT_THROW(with_bad.model(original.action, "energy"), emotune::ModelFormatError);
  EXPECT_THROW(with_bad.model(original.action, "energy"), emotune::ModelFormatError);  // every time
  const MotionModel& second = result.models[1];
  ASSERT_NE(second.action, original.action);
  EXPECT_EQ(with_bad.synthesize(second.action, "energy", 0.5).frame_count(), second.synthesize(0.5).frame_count());
  std::vector<std::filesystem::path> models;
  for (const auto& e : std::filesystem::directory_iterator(dir))
    if (e.path().filename() != "garbage.yml") models.push_back(e.path());
  for (const auto& m : models) std::filesystem::remove(m);
  EXPECT_THROW(MotionLibrary::load(dir.string()), std::runtime_error);  // no readable model
  EXPECT_THROW(MotionLibrary::load((dir / "none").string()), std::runtime_error);
  std::filesystem::remove_all(dir);
}

// Expects parse_motion_model to refuse `text` with an error naming `field` and `problem`.
void expect_motion_model_refused(const std::string& text, const std::string& field, const std::string& problem) {
  try {
    parse_motion_model(text, "edited.yml");
    ADD_FAILURE() << "accepted a motion model with a bad " << field;
  } catch (const emotune::ModelFormatError& e) {
    EXPECT_EQ(e.file(), "edited.yml");
    EXPECT_NE(e.field().find(field), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find(problem), std::string::npos) << e.what();
  }
}

TEST(MotionModel, ParsesFromMemoryAndRefusesCountsThatOverflowAndReversedRanges) {
  const TrainingResult result = train_motion_models(takes(), MotionModelTrainer{});
  const MotionModel& original = result.models.at(0);
  const auto file = std::filesystem::temp_directory_path() / ("emotune_motion_text_" + std::to_string(::getpid()) + ".yml");
  save_motion_model(file.string(), original);
  const std::string text((std::istreambuf_iterator<char>(std::ifstream(file).rdbuf())), std::istreambuf_iterator<char>());
  std::filesystem::remove(file);
  const MotionModel parsed = parse_motion_model(text, "memory.yml");
  const Motion a = original.synthesize(0.7), b = parsed.synthesize(0.7);
  ASSERT_EQ(a.frame_count(), b.frame_count());
  EXPECT_LT((a.positions - b.positions).cwiseAbs().maxCoeff(), 1e-6);

  auto edited = [&](const std::string& from, const std::string& to) {
    std::string t = text;
    const auto at = t.find(from);
    EXPECT_NE(at, std::string::npos) << from;
    if (at != std::string::npos) t.replace(at, from.size(), to);
    return t;
  };
  // 10^9 keyframes times the width of a keyframe overflowed an int (undefined behaviour).
  expect_motion_model_refused(edited("keyframes: " + std::to_string(original.keyframes), "keyframes: 1000000000"),
                              "regressor", "does not match the motion vector");
  // A reversed range would reach std::clamp(s, min, max) with min > max (undefined behaviour).
  expect_motion_model_refused(edited("max_training_strength: ", "max_training_strength: -1.0e+9 #"),
                              "max_training_strength", "below min_training_strength");
  expect_motion_model_refused(edited("keyframes: " + std::to_string(original.keyframes), "keyframes: 3000000000"),
                              "line ", "integer 3000000000 does not fit in 32 bits");
}

// The tempo: synthesis runs at the mean joint speed (or lasts the duration) the tempo line
// gives at every strength; beyond the training strengths the poses stay and only the
// timing moves on.
TEST(MotionModel, SynthesisFollowsTheTempoAndKeepsPosesBeyondTheTrainingStrengths) {
  MotionModelTrainer keyframes;
  keyframes.synthesis = MotionModelTrainer::Synthesis::Keyframes;
  const TrainingResult result = train_motion_models(takes(), keyframes);
  const MotionModel& chosen = result.models[1].action == "walk" ? result.models[1] : result.models[0];
  // With registered poses the travel (the per-take vector) is what the tempo times, and
  // the poses follow over its duration, longer only where the speed limiter slows them.
  MotionModel model = chosen;
  model.registered_poses.reset();
  if (chosen.registered_poses) {
    for (double s : {-0.5, 0.0, 0.5, 1.0, 1.5})
      EXPECT_GE(chosen.synthesize(s).duration(), model.synthesize(s).duration() - 1.5 / model.frame_rate) << s;
  }
  ASSERT_EQ(model.tempo.line.output_dimension(), 1);
  const bool by_speed = model.tempo.target != TempoTarget::Duration;
  const auto timing = [&](double s) {
    Motion m = model.synthesize(s);
    m.positions *= m.metres_per_unit;
    switch (model.tempo.target) {
      case TempoTarget::MeanJointSpeed: return joint_speeds(m).mean();
      case TempoTarget::MeanWristSpeed: return mean_wrist_speed(m);
      case TempoTarget::Duration: break;
    }
    return m.duration();
  };
  // Frames are sampled at the source rate, so the time scaling is exact only up to a frame.
  for (double s : {-0.5, 0.0, 0.5, 1.0}) EXPECT_NEAR(timing(s), model.tempo_at(s), 0.05 * model.tempo_at(s)) << s;
  // Beyond the training strengths the speed limiter may slow segments down, never speed up.
  ASSERT_LT(model.max_training_strength, 1.5);
  if (by_speed) {
    EXPECT_LE(timing(1.5), 1.05 * model.tempo_at(1.5));
  } else {
    EXPECT_GE(timing(1.5), 0.95 * model.tempo_at(1.5));
  }
  EXPECT_EQ(model.motion_vector_at(1.5), model.motion_vector_at(model.max_training_strength));
  EXPECT_NE(model.motion_vector_at(0.5), model.motion_vector_at(model.max_training_strength));
  // More energy: faster and shorter, which a uniform time scaling can do, so the tempo
  // goes on beyond the training strengths; held, it would stop with the poses.
  EXPECT_FALSE(model.tempo.held());
  EXPECT_NE(model.tempo_at(1.5), model.tempo_at(model.max_training_strength));
  MotionModel held = model;
  held.tempo.beyond_training = Tempo::Beyond::MotionHeld;
  EXPECT_EQ(held.tempo_at(1.5), held.tempo_at(model.max_training_strength));
  EXPECT_EQ(held.tempo_at(0.5), model.tempo_at(0.5));
  EXPECT_TRUE(model.synthesize_unchecked(3.0).positions.allFinite());
  // What is held beyond the training strengths is said, and nothing inside them.
  EXPECT_EQ(model.beyond_training_note(0.5), "");
  EXPECT_NE(model.beyond_training_note(1.5).find("the poses are those at"), std::string::npos);
  EXPECT_NE(held.beyond_training_note(1.5).find("the motion is the one at"), std::string::npos);

  // A version-1 file (no tempo) still loads and keeps Eq. 2's timing.
  MotionModel old = model;
  old.tempo = {};
  EXPECT_EQ(old.tempo_at(0.5), 0.0);
  EXPECT_TRUE(old.synthesize(0.5).positions.allFinite());
}

// Keyframes registered across the action's takes: the trainer's registered features have
// the per-take shape, a model forced onto them says so, synthesizes sanely and keeps it
// through its file (version 8), with its tempo target and whether the tempo is held.
TEST(MotionModel, RegisteredKeyframesTrainSaveAndLoad) {
  MotionModelTrainer trainer;
  trainer.synthesis = MotionModelTrainer::Synthesis::Keyframes;
  std::vector<int> walk;
  for (int i = 0; i < static_cast<int>(takes().size()); ++i)
    if (takes()[i].action == "walk") walk.push_back(i);
  const std::vector<Matrix> registered = trainer.registered_features(takes(), walk);
  const std::vector<Matrix> per_take = trainer.features(takes());
  ASSERT_EQ(registered.size(), walk.size());
  for (std::size_t k = 0; k < walk.size(); ++k) {
    EXPECT_EQ(registered[k].rows(), 13);
    EXPECT_EQ(registered[k].cols(), per_take[walk[k]].cols());
    EXPECT_TRUE(registered[k].allFinite());
  }
  trainer.keyframe_choice = MotionModelTrainer::KeyframeChoice::Registered;
  const TrainingResult result = train_motion_models(takes(), trainer);
  ASSERT_EQ(result.models.size(), 2u);
  MotionModel model = result.models[0];
  EXPECT_EQ(model.keyframe_source, KeyframeSource::Registered);
  const StrengthResponse r = strength_response(model);
  EXPECT_TRUE(r.finite);
  EXPECT_LT(r.worst_bone_error, 0.01);
  EXPECT_LE(r.peak_joint_speed, r.speed_limit);

  model.tempo.target = TempoTarget::MeanWristSpeed;
  model.tempo.beyond_training = Tempo::Beyond::MotionHeld;
  const auto path = std::filesystem::temp_directory_path() / "emotune_registered_model.yml";
  save_motion_model(path.string(), model);
  const MotionModel loaded = load_motion_model(path.string());
  EXPECT_EQ(loaded.keyframe_source, KeyframeSource::Registered);
  EXPECT_TRUE(loaded.tempo.held());
  EXPECT_EQ(loaded.tempo.target, TempoTarget::MeanWristSpeed);
  EXPECT_LT((loaded.synthesize(1.2).positions - model.synthesize(1.2).positions).cwiseAbs().maxCoeff(), 1e-6);

  // A version-2 file (none of these keys) loads with the tempo extrapolating and per-take keyframes.
  std::string text((std::istreambuf_iterator<char>(std::ifstream(path).rdbuf())), std::istreambuf_iterator<char>());
  for (const std::string line : {"tempo_held: 1\n", "keyframes_registered: 1\n", "registered_poses: 0\n"}) {
    ASSERT_NE(text.find(line), std::string::npos) << line;
    text.erase(text.find(line), line.size());
  }
  ASSERT_NE(text.find("version: 8"), std::string::npos);
  text.replace(text.find("version: 8"), 10, "version: 2");
  std::ofstream(path) << text;
  const MotionModel version2 = load_motion_model(path.string());
  EXPECT_FALSE(version2.tempo.held());
  EXPECT_EQ(version2.keyframe_source, KeyframeSource::PerTake);
  EXPECT_EQ(version2.tempo.target, TempoTarget::MeanWristSpeed);
  std::filesystem::remove(path);
}

// Registered poses with the travel per take: the synthesized root ends where the per-take
// vector alone takes it, over the same duration, the root-relative poses are the
// registered vector's, and the model keeps all of it through its file (version 8). No
// detail here, so that the poses are the registered vector's alone (test_motion_detail.cpp
// tests the detail).
TEST(MotionModel, RegisteredPosesKeepThePerTakeTravel) {
  MotionModelTrainer trainer;
  trainer.keyframe_choice = MotionModelTrainer::KeyframeChoice::RegisteredPoses;
  trainer.detail_donors_per_class = 0;
  trainer.synthesis = MotionModelTrainer::Synthesis::Keyframes;
  const TrainingResult result = train_motion_models(takes(), trainer);
  ASSERT_EQ(result.models.size(), 2u);
  const MotionModel& model = result.models[0];
  ASSERT_TRUE(model.registered_poses);
  EXPECT_EQ(model.keyframe_source, KeyframeSource::PerTake);
  EXPECT_STREQ(keyframes_name(model), "registered poses");
  const StrengthResponse r = strength_response(model);
  EXPECT_TRUE(r.finite);
  EXPECT_LT(r.worst_bone_error, 0.01);
  EXPECT_LE(r.peak_joint_speed, r.speed_limit);

  const Motion synthesized = model.synthesize(0.5);
  DecodeOptions timed;
  timed.tempo = model.tempo_at(0.5);
  const Motion travel = decode(model, model.motion_vector_at(0.5), timed);
  const int root = model.root_joint;
  EXPECT_NEAR(synthesized.duration(), travel.duration(), 1.5 / model.frame_rate);
  const Eigen::Index last = synthesized.positions.rows() - 1, travel_last = travel.positions.rows() - 1;
  EXPECT_NEAR(synthesized.positions(last, 3 * root), travel.positions(travel_last, 3 * root), 1e-9);
  EXPECT_NEAR(synthesized.positions(last, 3 * root + 2), travel.positions(travel_last, 3 * root + 2), 1e-9);
  const Vector registered = model.pose_vector_at(0.5);
  MotionModel poses_only = model;
  poses_only.pca = model.registered_poses->pca;
  poses_only.tempo.target = TempoTarget::Duration;
  DecodeOptions lasting;
  lasting.tempo = travel.duration();
  const Motion posed = decode(poses_only, registered, lasting);
  ASSERT_EQ(posed.positions.rows(), synthesized.positions.rows());
  EXPECT_LT((root_relative_poses(posed.positions, root) - root_relative_poses(synthesized.positions, root))
                .cwiseAbs()
                .maxCoeff(),
            1e-9);

  const auto path = std::filesystem::temp_directory_path() / "emotune_registered_poses_model.yml";
  save_motion_model(path.string(), model);
  const MotionModel loaded = load_motion_model(path.string());
  EXPECT_TRUE(loaded.registered_poses.has_value());
  EXPECT_LT((loaded.synthesize(1.2).positions - model.synthesize(1.2).positions).cwiseAbs().maxCoeff(), 1e-6);
  // A version-3 file has no registered poses.
  std::string text((std::istreambuf_iterator<char>(std::ifstream(path).rdbuf())), std::istreambuf_iterator<char>());
  text.replace(text.find("version: 8"), 10, "version: 3");
  std::ofstream(path) << text;
  EXPECT_FALSE(load_motion_model(path.string()).registered_poses.has_value());
  std::filesystem::remove(path);
}

TEST(MotionModel, RefusesActionWithoutNeutralOrStrongestClass) {
  std::vector<Take> only_low;
  for (const auto& t : takes())
    if (t.style != "active") only_low.push_back(t);
  const TrainingResult result = train_motion_models(only_low, MotionModelTrainer{});
  EXPECT_TRUE(result.models.empty());
  ASSERT_EQ(result.skipped.size(), 2u);
  EXPECT_NE(result.skipped[0].find("no 'normal' or no 'active' take"), std::string::npos) << result.skipped[0];
}

TEST(MotionEvaluation, ProtocolsRunOnSyntheticTakes) {
  const MotionModelTrainer trainer;
  const auto features = trainer.features(takes());
  const EmotionScale& energy = *find_emotion_scale("energy");
  const TakeSplit split = split_half(takes(), energy, 1);
  EXPECT_EQ(split.train.size(), 24u);
  EXPECT_EQ(split.test.size(), 24u);
  RankingProtocol protocol;
  protocol.repeats = 2;
  protocol.pair_fractions = {0.3};
  protocol.pca_components = {10};
  const auto rows = heldout_ranking(takes(), features, energy, trainer, protocol);
  ASSERT_EQ(rows.size(), 6u);  // 2 actions x (per-action, pooled, baseline)
  for (const auto& r : rows) {
    EXPECT_EQ(r.test_pairs, 48);  // 4 test takes per class: 3 x 16 ordered pairs
    EXPECT_GT(r.accuracy, 0.9) << r.action << " " << r.method;
  }
  const auto loao = leave_one_action_out(takes(), features, energy, trainer);
  ASSERT_EQ(loao.size(), 6u);
  EXPECT_EQ(loao.back().action, "all");
  const auto errors = heldout_synthesis_error(takes(), features, energy, trainer);
  ASSERT_EQ(errors.size(), 2u);
  for (const auto& e : errors) {
    EXPECT_EQ(e.takes, 12);
    EXPECT_GT(e.model, 0.0);
    EXPECT_LT(e.model, 0.5);
  }
  EXPECT_LT(keyframe_reconstruction_error(takes(), 13), 0.05);
}

TEST(MotionEvaluation, RidgeBaselineOrdersALinearTrend) {
  Matrix X(6, 2);
  X << 0, 1, 1, 0, 2, 1, 3, 0, 4, 1, 5, 0;
  const Vector s = ridge_scores(X, {0, 0, 1, 1, 2, 2}, X, 0.1);
  for (int i = 1; i < 6; ++i) EXPECT_GT(s[i], s[i - 1] - 0.2);
  EXPECT_GT(s[5], s[0]);
}

TEST(MotionModel, PerActionZScoreScalesEachActionByItsOwnTakes) {
  ActionScales scales;
  Matrix rows(4, 2);
  rows << 0, 10, 2, 10, 100, 0, 104, 0;
  scales.fit(rows, {"a", "a", "b", "b"});
  const Matrix z = scales.apply(rows, {"a", "a", "b", "b"});
  EXPECT_NEAR(z(0, 0), -1.0, 1e-12);
  EXPECT_NEAR(z(3, 0), 1.0, 1e-12);
  EXPECT_NEAR(z(1, 1), 0.0, 1e-12);  // a constant column stays 0 (scale 1)
  Matrix other(1, 2);
  other << 1, 1;
  EXPECT_THROW(scales.apply(other, {"c"}), emotune::InvalidArgument);
  scales.fit(rows.topRows(2), {"b", "b"});  // an action learnt once keeps its scales
  EXPECT_NEAR(scales.apply(rows.bottomRows(1), {"b"})(0, 0), 1.0, 1e-12);

  // A pooled ranker on z-scored inputs still gives each action's classes in order, with
  // 0 and 1 on its neutral and strongest means; Chosen resolves to one of the two.
  MotionModelTrainer trainer;
  trainer.ranker_scaling = RankerScaling::PerActionZScore;
  const auto features = trainer.features(takes());
  std::vector<int> all(takes().size());
  std::iota(all.begin(), all.end(), 0);
  const EmotionScale& energy = *find_emotion_scale("energy");
  const MotionModel model = trainer.train(takes(), features, energy, "walk", all, "pooled");
  double sum[3] = {0, 0, 0};
  for (const auto& t : takes())
    if (t.action == "walk") sum[energy.level(t.style)] += model.strength(t.motion) / 8;
  EXPECT_LT(sum[0], sum[1]);
  EXPECT_NEAR(sum[1], 0.0, 1e-6);
  EXPECT_NEAR(sum[2], 1.0, 1e-6);
  std::pair<double, double> accuracy;
  const RankerScaling chosen = choose_ranker_scaling(takes(), features, energy, trainer, all, &accuracy);
  EXPECT_NE(chosen, RankerScaling::Chosen);
  EXPECT_GT(accuracy.first, 0.5);
  EXPECT_GT(accuracy.second, 0.5);
  EXPECT_THROW(MotionModelTrainer{}.scaled_ranking_vectors(takes(), features, all, nullptr, nullptr), std::logic_error);
}
