// train-motion, eval-motion, synth, motion-stats: the motion models on the command line.
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <iostream>
#include <map>
#include <set>
#include <unistd.h>

#include <nlohmann/json.hpp>

#include "commands.h"
#include "emotune/core/parallel.h"
#include "emotune/core/safe_file.h"
#include "emotune/motion/motion_model_io.h"
#include "emotune/motion/motion_evaluation.h"
#include "emotune/motion/motion_features.h"
#include "emotune/motion/motion_library.h"
#include "emotune/motion/motion_training.h"
#include "emotune/motion/normalization.h"
#include "emotune/motion/take_labels.h"
#include "numeric_options.h"
#include "progress_bar.h"

namespace emotune::cli {
namespace fs = std::filesystem;
using namespace emotune::motion;
using nlohmann::json;

namespace {

double seconds_since(std::chrono::steady_clock::time_point start) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
}

json finite_or_null(double v) { return std::isfinite(v) ? json(v) : json(nullptr); }

// How motion files are read: --units, --up, --keep-first-frame, and for training data
// --labels.
struct ReadingOptions {
  std::string units, up, labels;
  bool keep_first_frame = false;

  MotionReadOptions read() const {
    MotionReadOptions o;
    o.keep_first_frame = keep_first_frame;
    LengthUnit unit;
    UpAxis axis;
    if (!units.empty() && parse_length_unit(units, &unit)) o.unit = unit;
    if (!up.empty() && parse_up_axis(up, &axis)) o.up = axis;
    return o;
  }
};

void add_reading_options(CLI::App* command, ReadingOptions& o, bool with_labels) {
  command
      ->add_option("--units", o.units,
                   "Length unit of the files: m, dm, cm, mm, in, asf (CMU, 1/0.45 inch) or metres per unit "
                   "(default: decided from the skeleton's leg length)")
      ->check(CLI::Validator(
          [](std::string& text) -> std::string {
            LengthUnit unit;
            return parse_length_unit(text, &unit) ? "" : "'" + text + "' is not m, dm, cm, mm, in, asf or a positive number";
          },
          "UNIT"));
  command
      ->add_option("--up", o.up, "Up axis of the files: x, y, z, -x, -y or -z (default: decided from the rest pose)")
      ->check(CLI::Validator(
          [](std::string& text) -> std::string {
            UpAxis up;
            return parse_up_axis(text, &up) ? "" : "'" + text + "' is not x, y, z, -x, -y or -z";
          },
          "AXIS"));
  command->add_flag("--keep-first-frame", o.keep_first_frame,
                    "Keep a leading reference pose (a T-pose in frame 1, left out by default)");
  if (with_labels)
    command
        ->add_option("--labels", o.labels,
                     "CSV of labels (columns file, action, class or emotion + strength); files it does not "
                     "name are labelled by their names")
        ->check(CLI::ExistingFile);
}

// One line per thing reading decided that a user should know: the unit and axis of the
// first take, files whose unit or axis differs from it, reference poses left out, and
// each file's warnings.
json reading_summary(const std::vector<Take>& takes, bool quiet) {
  json summary = {{"reference_poses_left_out", 0}, {"warnings", json::array()}};
  if (takes.empty()) return summary;
  const MotionReadReport& first = takes.front().reading;
  summary["unit"] = first.units.unit.name;
  summary["metres_per_unit"] = first.units.unit.metres;
  summary["unit_reason"] = first.units.unit_reason;
  summary["up_axis"] = up_axis_name(first.units.up);
  summary["up_reason"] = first.units.up_reason;
  int left_out = 0;
  for (const auto& t : takes) {
    left_out += t.reading.reference_pose_left_out;
    for (const auto& w : t.reading.warnings) summary["warnings"].push_back(t.path + ": " + w);
    if (t.reading.units.unit.metres != first.units.unit.metres || !(t.reading.units.up == first.units.up))
      summary["warnings"].push_back(t.path + ": read in " + t.reading.units.unit.long_name + ", " +
                                    up_axis_name(t.reading.units.up) + " up, unlike " + takes.front().path +
                                    " (--units and --up set one for all)");
  }
  summary["reference_poses_left_out"] = left_out;
  if (!quiet) {
    std::printf("Units: %s (%s); up axis %s (%s)\n", first.units.unit.long_name.c_str(), first.units.unit_reason.c_str(),
                up_axis_name(first.units.up).c_str(), first.units.up_reason.c_str());
    if (left_out)
      std::printf("Left out the reference pose (frame 1) of %d of %zu takes (--keep-first-frame keeps it)\n", left_out,
                  takes.size());
  }
  if (!quiet)  // with --json they are in the report
    for (const auto& w : summary["warnings"]) std::cerr << "emotune: warning: " << w.get<std::string>() << "\n";
  return summary;
}

// Loads the takes of `dirs`, reporting failures on stderr; returns false if any failed.
// Throws std::runtime_error for a labels file that cannot be read.
bool load(const std::vector<std::string>& dirs, int jobs, bool quiet, const ReadingOptions& reading,
          std::vector<Take>* takes, std::vector<LoadFailure>* failures) {
  std::map<std::string, TakeName> labels;
  TakeLoadOptions options;
  options.read = reading.read();
  if (!reading.labels.empty()) {
    labels = read_take_labels(reading.labels);
    options.labels = &labels;
  }
  ProgressBar bar("reading motions", !quiet);
  *takes = load_takes(
      dirs, jobs, failures, [&](std::size_t done, std::size_t total) { bar.update(done, total); }, options);
  bar.finish();
  for (const auto& f : *failures) std::cerr << "emotune: " << f.path << ": " << f.message << "\n";
  return failures->empty();
}

// --- train-motion --------------------------------------------------------------------

json expressiveness_json(const Expressiveness& e) {
  json row = {{"action", e.action}, {"emotion", e.emotion}, {"meets_goal", e.meets_goal()}};
  for (const ExpressivenessAt& at : e.at) {
    json s = {{"strength", at.strength}, {"class_takes", at.class_takes}};
    for (int q = 0; q < kExpressivenessQuantities; ++q)
      s[expressiveness_quantity_name(q)] = {{"synthesized", finite_or_null(expressiveness_quantity(at.synthesized, q))},
                                            {"class_mean", finite_or_null(expressiveness_quantity(at.class_mean, q))},
                                            {"ratio", finite_or_null(at.ratio(q))},
                                            {"within_goal", at.within_goal(q)}};
    row["at"].push_back(s);
  }
  for (int q = 0; q < kExpressivenessQuantities; ++q) row["monotone"][expressiveness_quantity_name(q)] = e.monotone[q];
  return row;
}

// What of the ±15 % goal `e` misses, e.g. "hands at 0 (0.67), hand cycles not monotone";
// empty when it meets it.
std::string expressiveness_misses(const Expressiveness& e) {
  std::string out;
  char buffer[96];
  for (const ExpressivenessAt& at : e.at)
    for (int q = 0; q < kExpressivenessQuantities; ++q)
      if (!at.within_goal(q)) {
        std::snprintf(buffer, sizeof buffer, "%s%s at %.0f (%.2f)", out.empty() ? "" : ", ",
                      expressiveness_quantity_name(q), at.strength, at.ratio(q));
        out += buffer;
      }
  for (int q = 0; q < kExpressivenessQuantities; ++q)
    if (!e.monotone[q]) out += std::string(out.empty() ? "" : ", ") + expressiveness_quantity_name(q) + " not monotone";
  return out;
}


struct TrainOptions {
  std::vector<std::string> data;
  std::string out;
  int jobs = 0, pca = 40;
  bool json = false, overwrite = false;
  MotionModelTrainer::KeyframeChoice keyframes = MotionModelTrainer::KeyframeChoice::Chosen;
  MotionModelTrainer::Synthesis synthesis = MotionModelTrainer::Synthesis::Exemplars;
  ReadingOptions reading;
};

// Why the model file `path` may not be written ("" when it may): the rule of every output.
std::string output_refusal(const std::string& path, bool overwrite, const std::vector<Take>& takes) {
  std::vector<fs::path> inputs;
  for (const Take& take : takes) inputs.push_back(take.path);
  try {
    check_output_file(path, overwrite, inputs);
  } catch (const FileError& e) {
    return e.what();
  }
  return {};
}

int run_train(const TrainOptions& o) {
  const auto start = std::chrono::steady_clock::now();
  MotionModelTrainer trainer;
  trainer.pca_components = o.pca;
  trainer.keyframe_choice = o.keyframes;
  trainer.synthesis = o.synthesis;
  {
    std::error_code ec;
    if (fs::exists(o.out, ec) && !fs::is_directory(o.out, ec))
      throw CLI::ValidationError("-o", "'" + o.out + "' is not a folder: -o names the folder for the model files");
  }
  fs::create_directories(o.out);
  json report = {{"models", json::array()}, {"scopes", json::array()}, {"skipped", json::array()},
                 {"failures", json::array()}, {"reading", json::array()}};
  bool ok = true;
  std::set<std::string> written;
  std::size_t trained = 0;  // models trained, written or not (a file in the way is its own error)
  // Each folder is one training set (one skeleton, one capture session).
  for (const auto& dir : o.data) {
    std::vector<Take> takes;
    std::vector<LoadFailure> failures;
    ok = load({dir}, o.jobs, o.json, o.reading, &takes, &failures) && ok;
    for (const auto& f : failures) report["failures"].push_back({{"file", f.path}, {"error", f.message}});
    json reading = reading_summary(takes, o.json);
    reading["data"] = dir;
    report["reading"].push_back(reading);
    if (takes.empty()) {
      std::cerr << "emotune train-motion: " << dir << ": no usable motion file\n";
      ok = false;
      continue;
    }
    if (const std::string why = why_no_model_can_train(takes); !why.empty())
      std::cerr << "emotune train-motion: " << dir << ": " << why << "\n";
    const TrainingResult result = train_motion_models(takes, trainer);
    trained += result.models.size();
    for (const auto& s : result.skipped) {
      report["skipped"].push_back(dir + ": " + s);
      if (!o.json) std::printf("%s: skipped %s\n", dir.c_str(), s.c_str());
    }
    for (std::size_t i = 0; i < result.models.size(); ++i) {
      const MotionModel& m = result.models[i];
      const std::string path = (fs::path(o.out) / (m.emotion + "_" + m.action + ".yml")).string();
      json entry = {{"action", m.action},
                    {"emotion", m.emotion},
                    {"data", dir},
                    {"ranker_scope", m.ranker_scope},
                    {"tempo", tempo_target_name(m.tempo.target)},
                    {"tempo_held", m.tempo.held()},
                    {"keyframes", keyframes_name(m)},
                    {"detail_gain", m.detail.empty() ? 0.0 : m.detail.gain},
                    {"file", path},
                    {"ranker_seconds", result.times[i].ranker},
                    {"regressor_seconds", result.times[i].regressor},
                    {"error", nullptr}};
      // The ±15 % goal on the action's own held-out takes, where the detail's
      // cross-validation measured it.
      if (const auto& heldout = result.times[i].heldout) {
        entry["heldout_expressiveness"] = expressiveness_json(*heldout);
        if (const std::string misses = expressiveness_misses(*heldout); !misses.empty()) {
          const std::string warning = m.emotion + " " + m.action +
                                      ": synthesis misses the class means by more than 15 % on held-out takes: " + misses;
          report["warnings"].push_back(warning);
          std::cerr << "emotune train-motion: warning: " << warning << "\n";
        }
      }
      if (written.count(path)) {
        entry["error"] = path + ": trained from two data folders; keeping the first";
      } else if (const std::string refused = output_refusal(path, o.overwrite, takes); !refused.empty()) {
        entry["error"] = refused;
      } else {
        save_motion_model(path, m);
        written.insert(path);
      }
      if (!entry["error"].is_null()) {
        std::cerr << "emotune train-motion: " << entry["error"].get<std::string>() << "\n";
        ok = false;
      }
      report["models"].push_back(entry);
    }
    for (const auto& c : result.choices) {
      report["scopes"].push_back(
          {{"data", dir},
           {"emotion", c.emotion},
           {"scope", c.scope},
           {"actions", c.actions},
           {"candidate_actions", c.candidates},
           {"measured_actions", c.measured_actions},
           {"ranker_scaling", c.scaling},
           {"loao_accuracy_global", c.global_loao_accuracy < 0 ? json(nullptr) : json(c.global_loao_accuracy)},
           {"loao_accuracy_zscore", c.zscore_loao_accuracy < 0 ? json(nullptr) : json(c.zscore_loao_accuracy)},
           {"per_action_accuracy", c.per_action_accuracy < 0 ? json(nullptr) : json(c.per_action_accuracy)},
           {"pooled_accuracy", c.pooled_accuracy < 0 ? json(nullptr) : json(c.pooled_accuracy)}});
      if (o.json) continue;
      std::printf("%s: %-10s ranker %-10s", dir.c_str(), c.emotion.c_str(), c.scope.c_str());
      if (c.per_action_accuracy >= 0)
        std::printf(" (held-out pairs on %d of %zu actions: per-action %.1f %%, pooled %.1f %%)",
                    c.measured_actions, c.candidates.size(), 100 * c.per_action_accuracy, 100 * c.pooled_accuracy);
      else
        std::printf(" (per-action not measurable: no action has 2 takes in every class)");
      if (c.scope == "pooled") {
        std::printf(", scaling %s", c.scaling.c_str());
        if (c.global_loao_accuracy >= 0)
          std::printf(" (leave one action out: global %.1f %%, per-action z-score %.1f %%)", 100 * c.global_loao_accuracy,
                      100 * c.zscore_loao_accuracy);
      }
      std::printf(", %zu of %zu models trained\n", c.actions.size(), c.candidates.size());
    }
  }
  report["seconds"] = seconds_since(start);
  if (trained == 0) {
    std::cerr << "emotune train-motion: no model trained: an action needs takes of its neutral style (normal) "
                 "and of the strongest style of a scale (happy, angry or active), and the ranker must order them\n";
    ok = false;
  }
  if (o.json)
    std::cout << report.dump(2) << "\n";
  else
    std::printf("%zu models written to %s in %.1f s\n", written.size(), o.out.c_str(), report["seconds"].get<double>());
  return ok ? kExitOk : kExitSomeFailed;
}

// --- eval-motion ---------------------------------------------------------------------

struct EvalOptions {
  std::string data, models;
  int jobs = 0, repeats = 3;
  bool json = false, expressiveness_only = false;
  MotionModelTrainer::KeyframeChoice keyframes = MotionModelTrainer::KeyframeChoice::Chosen;
  MotionModelTrainer::Synthesis synthesis = MotionModelTrainer::Synthesis::Exemplars;
  ReadingOptions reading;
};

json ranking_json(const RankingResult& r) {
  return {{"action", r.action},       {"emotion", r.emotion},         {"method", r.method},
          {"features", r.features},   {"scaling", r.scaling},         {"pair_fraction", r.pair_fraction}, {"accuracy", finite_or_null(r.accuracy)},
          {"worst", finite_or_null(r.worst)}, {"test_pairs", r.test_pairs}, {"train_seconds", r.train_seconds}};
}

// The expressiveness table: per action and strength the ratio synthesis / class mean of
// every quantity, a star where it misses the goal, and whether each is monotone.
void print_expressiveness(const std::vector<Expressiveness>& rows, const std::string& against) {
  std::printf("Expressiveness: synthesis / mean of the class's %s (goal %.2f-%.2f; * misses it):\n", against.c_str(),
              1 - kExpressivenessTolerance, 1 + kExpressivenessTolerance);
  std::printf("  %-10s %-22s %8s", "emotion", "action", "strength");
  for (int q = 0; q < kExpressivenessQuantities; ++q) std::printf(" %12s", expressiveness_quantity_name(q));
  std::printf("  %s\n", "takes");
  for (const Expressiveness& e : rows) {
    for (const ExpressivenessAt& at : e.at) {
      std::printf("  %-10s %-22s %8.0f", e.emotion.c_str(), e.action.c_str(), at.strength);
      for (int q = 0; q < kExpressivenessQuantities; ++q) std::printf(" %11.2f%s", at.ratio(q), at.within_goal(q) ? " " : "*");
      std::printf("  %d\n", at.class_takes);
    }
    std::string not_monotone;
    for (int q = 0; q < kExpressivenessQuantities; ++q)
      if (!e.monotone[q]) not_monotone += std::string(not_monotone.empty() ? "" : ", ") + expressiveness_quantity_name(q);
    std::printf("  %-10s %-22s %s%s\n", "", "", e.meets_goal() ? "PASS" : "FAIL",
                not_monotone.empty() ? "" : ("  not monotone from 0 to 1: " + not_monotone).c_str());
  }
}

int run_eval(const EvalOptions& o) {
  const auto start = std::chrono::steady_clock::now();
  std::vector<Take> takes;
  std::vector<LoadFailure> failures;
  const bool ok = load({o.data}, o.jobs, o.json, o.reading, &takes, &failures);
  if (takes.empty()) throw std::runtime_error(o.data + ": no usable motion file");
  const std::string unevaluable = why_no_model_can_train(takes);
  if (!unevaluable.empty()) throw std::runtime_error(o.data + ": nothing to evaluate: " + unevaluable);
  MotionModelTrainer trainer;
  trainer.keyframe_choice = o.keyframes;
  trainer.synthesis = o.synthesis;
  const std::vector<Matrix> features = trainer.features(takes);
  json report = {{"data", o.data}, {"takes", takes.size()}, {"failures", failures.size()}};
  if (!o.models.empty()) {
    // Given models against the class means of all the folder's takes of their action.
    const MotionLibrary library = MotionLibrary::load(o.models);
    std::vector<Expressiveness> rows;
    for (const MotionModelInfo& info : library.models()) {
      const EmotionScale* scale = find_emotion_scale(info.emotion);
      try {
        rows.push_back(expressiveness(library.model(info.action, info.emotion), takes, *scale));
      } catch (const InvalidArgument&) {
        continue;  // the folder has no takes of both classes of this action
      }
    }
    for (const auto& e : rows) report["expressiveness_of_models"].push_back(expressiveness_json(e));
    if (!o.json) print_expressiveness(rows, "takes in " + o.data + ", models " + o.models);
    if (o.expressiveness_only) {
      if (o.json) std::cout << report.dump(2) << "\n";
      return ok ? kExitOk : kExitSomeFailed;
    }
  }
  if (o.expressiveness_only) {
    for (const auto& scale : emotion_scales()) {
      const std::vector<Expressiveness> rows = heldout_expressiveness(takes, features, scale, trainer, 1);
      for (const auto& e : rows) report["emotions"][scale.name]["expressiveness"].push_back(expressiveness_json(e));
      if (!o.json && !rows.empty()) print_expressiveness(rows, "held-out takes (split 1)");
      for (const auto& e : heldout_synthesis_error(takes, features, scale, trainer, 1)) {
        report["emotions"][scale.name]["synthesis_error_cm"].push_back(
            {{"action", e.action}, {"split_seed", 1}, {"model", 100 * e.model}, {"class_mean", 100 * e.class_mean},
             {"beats_baseline", e.model < e.class_mean}});
        if (!o.json)
          std::printf("  held-out DTW error, split 1: %-22s model %6.2f cm, class mean %6.2f cm%s\n", e.action.c_str(),
                      100 * e.model, 100 * e.class_mean, e.model < e.class_mean ? "" : "   NOT better than the class mean");
      }
    }
    if (o.json) std::cout << report.dump(2) << "\n";
    return ok ? kExitOk : kExitSomeFailed;
  }
  report["reading"] = reading_summary(takes, o.json);
  report["keyframe_error_cm"] = 100 * keyframe_reconstruction_error(takes, trainer.keyframes);
  if (!o.json) std::printf("Keyframe reconstruction (q = %d): mean joint error %.2f cm over %zu takes\n",
                           trainer.keyframes, report["keyframe_error_cm"].get<double>(), takes.size());
  RankingProtocol protocol;
  protocol.repeats = o.repeats;
  MotionModelTrainer paper = trainer;  // the paper's ranker input: the motion vector
  paper.ranker_input = RankerInput::MotionVector;
  paper.ranker_scaling = RankerScaling::Global;  // the paper pools without it
  RankingProtocol ours = protocol;      // the statistics do not depend on the PCA
  ours.pca_components = {trainer.pca_components};
  for (const auto& scale : emotion_scales()) {
    json section;
    std::vector<RankingResult> heldout = heldout_ranking(takes, features, scale, paper, protocol);
    for (const auto& r : heldout_ranking(takes, features, scale, trainer, ours))
      if (r.method != "baseline ridge") heldout.push_back(r);
    // The default (scaling chosen on the training actions), then each scaling fixed, then
    // the paper's input.
    std::vector<RankingResult> loao = leave_one_action_out(takes, features, scale, trainer);
    for (RankerScaling fixed : {RankerScaling::Global, RankerScaling::PerActionZScore}) {
      MotionModelTrainer t = trainer;
      t.ranker_scaling = fixed;
      for (const auto& r : leave_one_action_out(takes, features, scale, t))
        if (r.method != "baseline ridge") loao.push_back(r);
    }
    for (const auto& r : leave_one_action_out(takes, features, scale, paper))
      if (r.method != "baseline ridge") loao.push_back(r);
    if (heldout.empty() && loao.empty()) continue;
    for (const auto& r : heldout) section["heldout"].push_back(ranking_json(r));
    for (const auto& r : loao) section["leave_one_action_out"].push_back(ranking_json(r));
    // The first split is the headline figure; the other repeats show how much it moves.
    for (int seed = 1; seed <= o.repeats; ++seed)
      for (const auto& e : heldout_synthesis_error(takes, features, scale, trainer, seed))
        section["synthesis_error_cm"].push_back({{"action", e.action}, {"split_seed", seed}, {"model", 100 * e.model},
                                                 {"class_mean", 100 * e.class_mean},
                                                 {"class_mean_with_detail", 100 * e.class_mean_detail},
                                                 {"detail_gain", e.detail_gain}, {"takes", e.takes},
                                                 {"beats_baseline", e.model < e.class_mean}});
    const std::vector<Expressiveness> expressive = heldout_expressiveness(takes, features, scale, trainer, 1);
    for (const auto& e : expressive) section["expressiveness"].push_back(expressiveness_json(e));
    report["emotions"][scale.name] = section;
    if (o.json) continue;
    std::printf("\n== %s ==\n", scale.name.c_str());
    if (!heldout.empty()) {
      std::printf("Held-out pairs, half of the takes train (mean of %d repeats, worst in brackets):\n", o.repeats);
      std::printf("  %-20s %-18s %-32s %-28s %6s %16s %6s %10s\n", "action", "method", "features", "scaling", "pairs%",
                  "accuracy %", "pairs", "train s");
      for (const auto& r : heldout)
        std::printf("  %-20s %-18s %-32s %-28s %6.0f %8.1f (%5.1f) %6d %10.4f\n", r.action.c_str(), r.method.c_str(),
                    r.features.c_str(), r.method == "ranker pooled" ? r.scaling.c_str() : "", 100 * r.pair_fraction,
                    100 * r.accuracy, 100 * r.worst, r.test_pairs, r.train_seconds);
    }
    if (!loao.empty()) {
      std::printf("Leave one action out (train on the other actions):\n");
      for (const auto& r : loao)
        std::printf("  %-20s %-16s %-30s %-28s %6.1f %% of %d pairs\n", r.action.c_str(), r.method.c_str(),
                    r.features.c_str(), r.scaling.c_str(), 100 * r.accuracy, r.test_pairs);
    }
    if (section.contains("synthesis_error_cm")) {
      std::printf("Held-out synthesis, mean joint error after DTW (cm):\n");
      for (const auto& e : section["synthesis_error_cm"])
        std::printf("  %-20s split %d  model %6.2f   class mean %6.2f   class mean + detail %6.2f   (detail gain %.1f, "
                    "%d takes)%s\n",
                    e["action"].get<std::string>().c_str(), e["split_seed"].get<int>(), e["model"].get<double>(),
                    e["class_mean"].get<double>(), e["class_mean_with_detail"].get<double>(),
                    e["detail_gain"].get<double>(), e["takes"].get<int>(),
                    e["beats_baseline"].get<bool>() ? "" : "   NOT better than the class mean");
    }
    if (!expressive.empty()) print_expressiveness(expressive, "held-out takes (split 1)");
  }
  // Models on all of the data, as train-motion makes them: timing and strength response.
  const auto train_start = std::chrono::steady_clock::now();
  const TrainingResult trained = train_motion_models(takes, trainer);
  report["train_all_seconds"] = seconds_since(train_start);
  if (!o.json) std::printf("\n== Models on all takes (%.2f s to train all) ==\n", report["train_all_seconds"].get<double>());
  for (std::size_t i = 0; i < trained.models.size(); ++i) {
    const MotionModel& m = trained.models[i];
    const StrengthResponse r = strength_response(m);
    const ClassMotion data = class_motion(takes, *find_emotion_scale(m.emotion), m.action);
    report["models"].push_back({{"action", m.action},
                                {"data_neutral_wrist_speed", finite_or_null(data.neutral_wrist_speed)},
                                {"data_strongest_wrist_speed", finite_or_null(data.strongest_wrist_speed)},
                                {"data_neutral_duration", finite_or_null(data.neutral_duration)},
                                {"data_strongest_duration", finite_or_null(data.strongest_duration)},
                                {"emotion", m.emotion},
                                {"ranker_scope", m.ranker_scope},
                                {"tempo", tempo_target_name(m.tempo.target)},
                                {"tempo_held", m.tempo.held()},
                                {"keyframes", keyframes_name(m)},
                                {"detail_gain", m.detail.empty() ? 0.0 : m.detail.gain},
                                {"ranker_seconds", trained.times[i].ranker},
                                {"regressor_seconds", trained.times[i].regressor},
                                {"rho_wrist_speed", finite_or_null(r.rho_wrist_speed)},
                                {"rho_duration", finite_or_null(r.rho_duration)},
                                {"worst_bone_error", r.worst_bone_error},
                                {"peak_joint_speed", r.peak_joint_speed},
                                {"speed_limit", r.speed_limit},
                                {"finite", r.finite}});
    if (!o.json)
      std::printf("  %-10s %-20s %-10s keyframes %-10s tempo %-16s%s detail %.1f ranker %.3f s regressor %.3f s  rho(wrist speed) %+.2f rho(duration) %+.2f  "
                  "bones %.2g %%  peak speed %.2f m/s (limit %.2f)  data: wrist %.2f -> %.2f m/s, duration %.2f -> "
                  "%.2f s%s\n",
                  m.emotion.c_str(), m.action.c_str(), m.ranker_scope.c_str(),
                  keyframes_name(m), tempo_target_name(m.tempo.target),
                  m.tempo.held() ? " (held)" : "", m.detail.empty() ? 0.0 : m.detail.gain, trained.times[i].ranker,
                  trained.times[i].regressor, r.rho_wrist_speed, r.rho_duration, 100 * r.worst_bone_error,
                  r.peak_joint_speed, r.speed_limit, data.neutral_wrist_speed, data.strongest_wrist_speed,
                  data.neutral_duration, data.strongest_duration, r.finite ? "" : "  NON-FINITE");
  }
  report["seconds"] = seconds_since(start);
  if (o.json) std::cout << report.dump(2) << "\n";
  return ok ? kExitOk : kExitSomeFailed;
}

// --- synth ---------------------------------------------------------------------------

struct SynthOptions {
  std::string action, emotion, out, models;
  double strength = 0.0;
  bool list = false, json = false, overwrite = false;
};

int run_synth(const SynthOptions& o, CLI::App& command) {
  if (!o.list) {  // before the models load
    if (o.action.empty() || o.emotion.empty() || o.out.empty() || command.count("--strength") == 0)
      throw CLI::RequiredError("synth needs --action, --emotion, --strength and -o (or --list)");
    const std::string ext = fs::path(o.out).extension().string();
    if (ext != ".bvh" && ext != ".csv") throw CLI::ValidationError("-o", "must end in .bvh or .csv: " + o.out);
    check_output_file(o.out, o.overwrite);
  }
  const std::string dir = o.models.empty() ? MotionLibrary::default_directory() : o.models;
  const MotionLibrary library = MotionLibrary::load(dir);
  if (o.list) {
    json list = json::array();
    for (const auto& m : library.models())
      list.push_back({{"action", m.action}, {"emotion", m.emotion}, {"ranker_scope", m.ranker_scope}, {"file", m.file}});
    json unreadable = json::array();
    for (const auto& u : library.unreadable()) {
      unreadable.push_back({{"file", u.file}, {"error", u.error}});
      std::cerr << "emotune synth: " << u.error << "\n";
    }
    if (o.json) {
      std::cout << json{{"models_directory", dir}, {"models", list}, {"unreadable", unreadable}}.dump(2) << "\n";
    } else {
      std::printf("Motion models in %s (strength %.1f .. %.1f; 0 = neutral, 1 = strongest class):\n", dir.c_str(),
                  kMinStrength, kMaxStrength);
      for (const auto& action : library.actions()) {
        std::string emotions;
        for (const auto& e : library.emotions(action)) emotions += (emotions.empty() ? "" : ", ") + e;
        std::printf("  %-22s %s\n", action.c_str(), emotions.c_str());
      }
    }
    return library.unreadable().empty() ? kExitOk : kExitSomeFailed;
  }
  const MotionModel& model = library.model(o.action, o.emotion);
  const auto start = std::chrono::steady_clock::now();
  const Motion motion = model.synthesize(o.strength);
  const double synth_seconds = seconds_since(start);
  save_motion(o.out, motion);
  const Motion metres = rescaled(motion, 1.0);
  const Matrix speeds = joint_speeds(metres);
  double wrist = 0.0;
  const auto wrists = wrist_joints(motion.skeleton);
  for (int j : wrists) wrist += speeds.col(j).mean() / wrists.size();
  json result = {{"output", o.out},
                 {"action", o.action},
                 {"emotion", o.emotion},
                 {"strength", o.strength},
                 {"ranker_scope", model.ranker_scope},
                 {"frames", motion.frame_count()},
                 {"frame_rate", motion.frame_rate},
                 {"duration", motion.duration()},
                 {"mean_wrist_speed", wrist},
                 {"peak_joint_speed", speeds.size() ? speeds.maxCoeff() : 0.0},
                 {"synthesis_seconds", synth_seconds}};
  const std::string beyond = model.beyond_training_note(o.strength);
  if (!beyond.empty()) result["beyond_training"] = beyond;
  // Which training take's detail plays (it switches where a slider crosses between donors);
  // none where the model's exemplars play.
  const DetailDonor* donor = model.exemplars.empty() ? model.detail.nearest(o.strength) : nullptr;
  result["detail_donor_strength"] = donor ? json(donor->strength) : json(nullptr);
  char detail[64] = "";
  if (donor) std::snprintf(detail, sizeof detail, "; detail of the take at strength %.2f", donor->strength);
  if (o.json)
    std::cout << result.dump(2) << "\n";
  else
    std::printf("%s: %s at %s %.2f, %d frames (%.2f s at %.0f Hz), mean wrist speed %.2f m/s%s%s%s\n", o.out.c_str(),
                o.action.c_str(), o.emotion.c_str(), o.strength, motion.frame_count(), motion.duration(),
                motion.frame_rate, wrist, detail, beyond.empty() ? "" : "; ", beyond.c_str());
  return kExitOk;
}

// --- motion-stats --------------------------------------------------------------------

struct StatsOptions {
  std::vector<std::string> files;
  bool json = false;
  ReadingOptions reading;
};

json motion_stats_json(const std::string& file, const MotionReadOptions& options) {
  MotionReadReport reading;
  const Motion raw = load_motion(file, options, &reading);
  const Motion m = rescaled(raw, 1.0);
  const Matrix speeds = joint_speeds(m);
  const Matrix lengths = bone_lengths(m);
  json joints = json::array();
  for (int j = 0; j < m.joint_count(); ++j) {
    json entry = {{"name", m.skeleton.joints[j].name}, {"parent", m.skeleton.joints[j].parent}};
    entry["mean_speed"] = finite_or_null(speeds.rows() ? speeds.col(j).mean() : 0.0);
    entry["peak_speed"] = finite_or_null(speeds.rows() ? speeds.col(j).maxCoeff() : 0.0);
    if (m.skeleton.joints[j].parent >= 0) {
      entry["bone_length"] = finite_or_null(lengths.col(j).mean());
      entry["bone_length_min"] = finite_or_null(lengths.col(j).minCoeff());
      entry["bone_length_max"] = finite_or_null(lengths.col(j).maxCoeff());
    }
    joints.push_back(entry);
  }
  // Values near the largest double read fine but overflow in differences and lengths.
  const bool finite = m.positions.allFinite() && speeds.allFinite() && lengths.allFinite();
  return {{"file", file},
          {"frames", m.frame_count()},
          {"frame_rate", m.frame_rate},
          {"duration", m.duration()},
          {"metres_per_unit", raw.metres_per_unit},
          {"unit", reading.units.unit.name},
          {"unit_reason", reading.units.unit_reason},
          {"unit_unsure", reading.units.unit_unsure},
          {"up_axis", up_axis_name(reading.units.up)},
          {"up_reason", reading.units.up_reason},
          {"up_unsure", reading.units.up_unsure},
          {"reference_pose_left_out", reading.reference_pose_left_out},
          {"warnings", reading.warnings},
          {"finite", finite},
          {"units", "metres, metres per second"},
          {"joints", joints}};
}

int run_stats(const StatsOptions& o) {
  int failures = 0;
  for (const auto& file : o.files) {
    json s;
    try {
      s = motion_stats_json(file, o.reading.read());
    } catch (const std::exception& e) {
      ++failures;
      if (o.json)
        std::cout << json{{"file", file}, {"error", e.what()}}.dump() << "\n";
      else
        std::cerr << "emotune motion-stats: " << e.what() << "\n";
      continue;
    }
    if (o.json) {
      std::cout << s.dump() << "\n";
      continue;
    }
    std::printf("%s: %d frames at %.1f Hz, %.2f s\n", file.c_str(), s["frames"].get<int>(),
                s["frame_rate"].get<double>(), s["duration"].get<double>());
    std::printf("  unit: %s\n  up axis: %s\n", s["unit_reason"].get<std::string>().c_str(),
                s["up_reason"].get<std::string>().c_str());
    if (s["reference_pose_left_out"].get<bool>())
      std::printf("  frame 1 is a reference pose (the rest pose, then a jump): left out (--keep-first-frame keeps it)\n");
    for (const auto& w : s["warnings"]) std::cerr << "emotune motion-stats: warning: " << file << ": " << w.get<std::string>() << "\n";
    if (!s["finite"].get<bool>()) std::printf("  NOT FINITE: positions, speeds or bone lengths overflow\n");
    std::printf("  %-16s %14s %14s %12s %20s\n", "joint", "mean speed m/s", "peak speed m/s", "bone m", "bone min..max m");
    for (const auto& j : s["joints"]) {
      auto value = [](const json& v) { return v.is_null() ? INFINITY : v.get<double>(); };
      std::printf("  %-16s %14.3f %14.3f", j["name"].get<std::string>().c_str(), value(j["mean_speed"]),
                  value(j["peak_speed"]));
      if (j.contains("bone_length"))
        std::printf(" %12.4f %9.4f..%.4f", value(j["bone_length"]), value(j["bone_length_min"]),
                    value(j["bone_length_max"]));
      std::printf("\n");
    }
  }
  return failures ? kExitSomeFailed : kExitOk;
}

// An option that takes one of `choices` by name.
template <typename T>
void add_choice_option(CLI::App* command, const std::string& name, T& value, const std::string& help,
                       const std::map<std::string, T>& choices) {
  command->add_option(name, value, help)->transform(CLI::CheckedTransformer(choices));
}

// --keyframes: which keyframes the regressor and the tempo learn from.
void add_keyframes_option(CLI::App* command, MotionModelTrainer::KeyframeChoice& choice) {
  using Choice = MotionModelTrainer::KeyframeChoice;
  add_choice_option(command, "--keyframes", choice,
                    "Keyframes for synthesis: per-take, registered (in phase across an action's takes), "
                    "registered-poses (registered poses, travel and timing per take) or chosen per model (default)",
                    std::map<std::string, Choice>{{"per-take", Choice::PerTake},
                                                  {"registered", Choice::Registered},
                                                  {"registered-poses", Choice::RegisteredPoses},
                                                  {"chosen", Choice::Chosen}});
}

// --synthesis: what a model's synthesis plays.
void add_synthesis_option(CLI::App* command, MotionModelTrainer::Synthesis& synthesis) {
  using Synthesis = MotionModelTrainer::Synthesis;
  add_choice_option(command, "--synthesis", synthesis,
                    "What synthesis plays: exemplars (one real take per class, blended in strength, for models "
                    "whose classes have 3 or more takes; default) or keyframes (the regressor's motion vector "
                    "through its keyframes, with tempo and detail)",
                    std::map<std::string, Synthesis>{{"exemplars", Synthesis::Exemplars},
                                                     {"keyframes", Synthesis::Keyframes}});
}

}  // namespace

void add_motion_commands(CLI::App& app, int& exit_code) {
  auto train = std::make_shared<TrainOptions>();
  CLI::App* t = app.add_subcommand("train-motion", "Train the motion emotion models (happiness, anger, energy) per action");
  t->add_option("--data", train->data, "Folders of BVH/PTD takes (file names carry action and style)")
      ->required()
      ->check(CLI::ExistingDirectory);
  t->add_option("-o,--output", train->out, "Output folder for the model files (<emotion>_<action>.yml)")->required();
  t->add_option("--pca", train->pca, "PCA components per keyframe feature (0: no PCA)")->check(CLI::Range(0, 10000));
  t->add_option("--jobs", train->jobs, "Threads for reading (0: all cores)")->check(integer_in(0, kMaxJobs));
  t->add_flag("--json", train->json, "Machine-readable report on stdout");
  t->add_flag("--overwrite", train->overwrite, "Replace existing model files");
  add_keyframes_option(t, train->keyframes);
  add_synthesis_option(t, train->synthesis);
  add_reading_options(t, train->reading, true);
  t->callback([train, &exit_code] { exit_code = run_train(*train); });

  auto eval = std::make_shared<EvalOptions>();
  CLI::App* e = app.add_subcommand("eval-motion", "Evaluate ranking, reconstruction and synthesis on a data folder");
  e->add_option("--data", eval->data, "Folder of BVH/PTD takes")->required()->check(CLI::ExistingDirectory);
  e->add_option("--repeats", eval->repeats, "Random half splits per setting")->check(CLI::Range(1, 100));
  e->add_option("--jobs", eval->jobs, "Threads for reading (0: all cores)")->check(integer_in(0, kMaxJobs));
  e->add_flag("--json", eval->json, "Machine-readable report on stdout");
  e->add_option("--models", eval->models, "Also measure these models' expressiveness against the folder's takes")
      ->check(CLI::ExistingDirectory);
  e->add_flag("--expressiveness-only", eval->expressiveness_only,
              "Only the expressiveness table (held-out, or of --models when given)");
  add_keyframes_option(e, eval->keyframes);
  add_synthesis_option(e, eval->synthesis);
  add_reading_options(e, eval->reading, true);
  e->callback([eval, &exit_code] { exit_code = run_eval(*eval); });

  auto synth = std::make_shared<SynthOptions>();
  CLI::App* s = app.add_subcommand("synth", "Synthesize a motion at an emotion strength, as BVH or CSV");
  s->add_option("--action", synth->action, "Action, e.g. walk (see --list)");
  s->add_option("--emotion", synth->emotion, "Emotion model")->check(CLI::IsMember({"anger", "happiness", "energy"}));
  s->add_option("--strength", synth->strength, "Strength, from -0.5 to 1.5 (the range the models are valid for): 0 = neutral, 1 = mean of the strongest class")
      ->check(number_in(kMinStrength, kMaxStrength));
  s->add_option("-o,--output", synth->out, "Output file, .bvh (source skeleton) or .csv (joint positions)");
  s->add_option("--models", synth->models, "Models folder (default: the shipped resources/motion)");
  s->add_flag("--list", synth->list, "List the actions and emotion models");
  s->add_flag("--json", synth->json, "Machine-readable result on stdout");
  s->add_flag("--overwrite", synth->overwrite, "Replace an existing output file");
  s->callback([synth, s, &exit_code] { exit_code = run_synth(*synth, *s); });

  auto stats = std::make_shared<StatsOptions>();
  CLI::App* m = app.add_subcommand("motion-stats", "Per joint mean and peak speed, duration and bone lengths of motions");
  m->add_option("files", stats->files, "BVH or PTD files")->required();
  m->add_flag("--json", stats->json, "One JSON object per file on stdout");
  add_reading_options(m, stats->reading, false);
  m->callback([stats, &exit_code] { exit_code = run_stats(*stats); });
}

}  // namespace emotune::cli
