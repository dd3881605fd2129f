// score, train-face, eval-face: the face model on the command line.
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <iostream>
#include <limits>
#include <memory>

#include <nlohmann/json.hpp>
#include <opencv2/core.hpp>

#include "commands.h"
#include "emotune/face/face_editor.h"
#include "emotune/face/face_training.h"
#include "emotune/face/lfw_dataset.h"
#include "emotune/core/safe_file.h"
#include "emotune/face/photo_io.h"
#include "face_json.h"
#include "numeric_options.h"
#include "progress_bar.h"

namespace emotune::cli {
namespace fs = std::filesystem;

namespace {

// --- score -------------------------------------------------------------------------

struct ScoreOptions {
  std::string model, landmarks;
  bool whole_image_face = false, json = false;
  std::vector<std::string> images;
};

std::string resolved_model_path(const std::string& option) {
  if (!option.empty()) return option;
  const std::string found = default_face_model_path();
  if (found.empty())
    throw std::runtime_error(
        "no face model given and the shipped one (resources/face/happiness.yml) was not found beside "
        "the executable: pass --model FILE or set EMOTUNE_FACE_MODEL");
  return found;
}

// The detector wants 8-bit pixels; 16-bit photos are scaled down (1/257) for detection only.
int run_score(const ScoreOptions& o) {
  const std::string model_path = resolved_model_path(o.model);
  const FaceModel model = load_face_model(model_path);
  LandmarkDetectorOptions detector_options;
  detector_options.model_path = o.landmarks;
  detector_options.whole_image_face = o.whole_image_face;
  LandmarkDetector detector(detector_options);
  const std::string key = model.attribute.empty() ? "happiness" : model.attribute;

  int failures = 0;
  for (const std::string& file : o.images) {
    nlohmann::json line = {{"file", file}, {"faces", nlohmann::json::array()}, {"error", nullptr}};
    std::string error;
    try {
      const Photo photo = read_photo(file);
      const cv::Mat image = detection_image(photo.pixels);
      const std::vector<DetectedFace> faces = detector.detect(image);
      if (faces.empty()) error = file + ": no face found";
      for (const auto& face : faces) line["faces"].push_back(face_json(face, model.score(image, face.landmarks), key));
    } catch (const std::exception& e) {
      error = e.what();
    }
    if (!error.empty()) {
      ++failures;
      line["error"] = error;
    }
    if (o.json) {
      std::cout << line.dump() << "\n";
    } else if (!error.empty()) {
      std::cerr << "emotune score: " << error << "\n";
    } else {
      for (std::size_t i = 0; i < line["faces"].size(); ++i) {
        const auto& f = line["faces"][i];
        std::printf("%s\tface %zu\tbox %d,%d,%dx%d\tcluster %d\t%s %+.3f\n", file.c_str(), i, f["box"][0].get<int>(),
                    f["box"][1].get<int>(), f["box"][2].get<int>(), f["box"][3].get<int>(), f["cluster"].get<int>(),
                    key.c_str(), f[key].get<double>());
      }
    }
    std::cout.flush();
  }
  return failures ? kExitSomeFailed : kExitOk;
}

// --- training data shared by train-face and eval-face --------------------------------

struct DataOptions {
  std::string lfw, attributes, expressions, attribute = "Smiling", cache, landmarks, sources = "both";
  int clusters = 12, jobs = 0;
  double cluster_prior = FaceModelTrainer{}.cluster_prior;
  double ranker_c = FaceModelTrainer{}.ranker.C;
  std::size_t max_pairs = FaceModelTrainer{}.max_pairs;
  int appearance_components = FaceModelTrainer{}.appearance_components;
  std::string zscores = FaceModelTrainer{}.cluster_statistics ? "cluster" : "all";

  void add_to(CLI::App& cmd) {
    cmd.add_option("--lfw", lfw, "LFW folder (holds images/, kumar_attributes_subset.tsv, expressions.csv)")
        ->required();
    cmd.add_option("--attributes", attributes, "Kumar attribute TSV (default: <lfw>/kumar_attributes_subset.tsv)");
    cmd.add_option("--expressions", expressions, "expression labels CSV (default: <lfw>/expressions.csv)");
    cmd.add_option("--attribute", attribute, "TSV column to learn; expressions.csv is used only for Smiling")
        ->capture_default_str();
    cmd.add_option("--sources", sources, "label sources: both, attribute or expressions")
        ->check(CLI::IsMember({"both", "attribute", "expressions"}))
        ->capture_default_str();
    cmd.add_option("--clusters", clusters, "pose clusters (k-means k)")->check(CLI::Range(1, 100))->capture_default_str();
    cmd.add_option("--cluster-prior", cluster_prior,
                   "faces' worth of weight on the all-faces ranker in each cluster's ranker (0: clusters alone, "
                   "as the paper; inf: one shared ranker)")
        ->check(number_in(0, std::numeric_limits<double>::infinity(), true))
        ->capture_default_str();
    cmd.add_option("--ranker-c", ranker_c, "RankSVM C")->check(number_in(1e-9, 1e9))->capture_default_str();
    cmd.add_option("--zscores", zscores, "strength statistics over the cluster's training faces or all of them")
        ->check(CLI::IsMember({"cluster", "all"}))
        ->capture_default_str();
    cmd.add_option("--max-pairs", max_pairs, "cap on training pairs per kind and source")
        ->check(integer_in(1, std::int64_t{1} << 40))
        ->capture_default_str();
    cmd.add_option("--appearance-components", appearance_components,
                   "principal components of the mouth's appearance the rankers read (0: landmarks only)")
        ->check(CLI::Range(0, 200))
        ->capture_default_str();
    cmd.add_option("--cache", cache, "landmark cache file (default: $XDG_CACHE_HOME/emotune/landmarks-<hash>.yml)");
    cmd.add_option("--landmarks", landmarks, "dlib 68-point model (default: $EMOTUNE_LANDMARKS or libdlib-data's)");
    cmd.add_option("--jobs", jobs, "threads for landmark extraction and training (0: all cores)")
        ->check(integer_in(0, kMaxJobs))
        ->capture_default_str();
  }

  bool uses_expressions() const { return sources != "attribute" && attribute == "Smiling"; }

  FaceModelTrainer trainer() const {
    FaceModelTrainer t;
    t.attribute = attribute == "Smiling" ? "happiness" : attribute;
    t.clustering.clusters = clusters;
    t.cluster_prior = cluster_prior;
    t.ranker.C = ranker_c;
    t.max_pairs = max_pairs;
    t.appearance_components = appearance_components;
    t.jobs = jobs;
    t.cluster_statistics = zscores == "cluster";
    return t;
  }

  FaceDataset load() const {
    if (sources == "expressions" && attribute != "Smiling")
      throw std::runtime_error("--sources expressions only applies to --attribute Smiling (happiness)");
    const std::string images = (fs::path(lfw) / "images").string();
    const std::vector<std::string> files = list_lfw_images(lfw);
    std::unordered_map<std::string, double> values;
    if (sources != "expressions")
      values = read_kumar_attribute(
          attributes.empty() ? (fs::path(lfw) / "kumar_attributes_subset.tsv").string() : attributes, attribute);
    std::unordered_map<std::string, std::string> labels;
    if (uses_expressions())
      labels = read_expressions(expressions.empty() ? (fs::path(lfw) / "expressions.csv").string() : expressions);

    LandmarkDetectorOptions detector_options;
    detector_options.model_path = landmarks;
    const std::string cache_path = cache.empty() ? default_landmark_cache_path(images) : cache;
    ProgressBar bar("landmarks");
    const LandmarkCache landmarks_found =
        cached_landmarks(images, files, cache_path, detector_options, jobs,
                         [&](std::size_t d, std::size_t t) { bar.update(d, t); },
                         [&](const std::string& note) { std::fprintf(stderr, "%s\n", note.c_str()); });
    bar.finish();
    const FaceDataset data = make_face_dataset(landmarks_found, values, labels, jobs);
    std::fprintf(stderr, "faces found: %zu of %zu images (%.2f%%); misses are left out. Labelled faces used: %d\n",
                 landmarks_found.found_count(), files.size(), 100.0 * landmarks_found.found_count() / files.size(),
                 data.size());
    return data;
  }
};

double seconds_since(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

int run_train(const DataOptions& o, const std::string& output, bool overwrite) {
  // Before the work (minutes of landmarks and training): a new file, or --overwrite.
  check_output_file(output, overwrite, {o.attributes, o.expressions, o.cache});
  const auto t0 = std::chrono::steady_clock::now();
  const FaceDataset data = o.load();
  const auto t1 = std::chrono::steady_clock::now();
  const FaceModel model = o.trainer().train(data);
  save_face_model(output, model);
  std::fprintf(stderr, "cluster sizes (training faces):");
  for (const auto& m : model.models) std::fprintf(stderr, " %d", m.training_faces);
  std::fprintf(stderr, "\nwrote %s (%s, %d clusters) in %.1f s (data %.1f s, training %.1f s)\n", output.c_str(),
               model.attribute.c_str(), model.clusters.size(), seconds_since(t0),
               std::chrono::duration<double>(t1 - t0).count(), seconds_since(t1));
  return kExitOk;
}

// --- eval-face -------------------------------------------------------------------------

nlohmann::json accuracies_json(const PairAccuracies& a) {
  const auto value = [](double v) { return std::isfinite(v) ? nlohmann::json(v) : nlohmann::json(nullptr); };
  return {{"attribute_diff_0.5", value(a.attribute_05)},   {"attribute_diff_0.5_pairs", a.attribute_05_pairs},
          {"attribute_diff_1.0", value(a.attribute_10)},   {"attribute_diff_1.0_pairs", a.attribute_10_pairs},
          {"happiness_vs_neutral", value(a.expression)}, {"happiness_vs_neutral_pairs", a.expression_pairs}};
}

std::string percent(double v) {
  char text[16];
  if (std::isfinite(v))
    std::snprintf(text, sizeof text, "%.2f", 100.0 * v);
  else
    std::snprintf(text, sizeof text, "-");
  return text;
}

void print_table(const char* title, const std::vector<FaceEvaluationRow>& rows) {
  std::printf("\n%s\n", title);
  std::printf("| training pairs | model d>=0.5 | model d>=1.0 | model happy>neutral | ridge d>=0.5 | ridge d>=1.0 | ridge happy>neutral |\n");
  std::printf("|---|---|---|---|---|---|---|\n");
  for (const auto& r : rows)
    std::printf("| %.0f%% | %s | %s | %s | %s | %s | %s |\n", 100 * r.fraction, percent(r.model.attribute_05).c_str(),
                percent(r.model.attribute_10).c_str(), percent(r.model.expression).c_str(),
                percent(r.baseline.attribute_05).c_str(), percent(r.baseline.attribute_10).c_str(),
                percent(r.baseline.expression).c_str());
  if (rows.empty()) return;
  const FaceEvaluationRow& last = rows.back();
  std::printf("\nper cluster at %.0f%% of the training pairs (test pairs with both faces in the cluster):\n",
              100 * last.fraction);
  std::printf("| cluster | d>=0.5 (pairs) | d>=1.0 (pairs) | happy>neutral (pairs) |\n|---|---|---|---|\n");
  for (std::size_t k = 0; k < last.per_cluster.size(); ++k) {
    const PairAccuracies& a = last.per_cluster[k];
    std::printf("| %zu | %s (%zu) | %s (%zu) | %s (%zu) |\n", k, percent(a.attribute_05).c_str(), a.attribute_05_pairs,
                percent(a.attribute_10).c_str(), a.attribute_10_pairs, percent(a.expression).c_str(),
                a.expression_pairs);
  }
}

nlohmann::json rows_json(const std::vector<FaceEvaluationRow>& rows) {
  nlohmann::json out = nlohmann::json::array();
  for (const auto& r : rows) {
    nlohmann::json clusters = nlohmann::json::array();
    for (const auto& c : r.per_cluster) clusters.push_back(accuracies_json(c));
    out.push_back({{"fraction", r.fraction},
                   {"model", accuracies_json(r.model)},
                   {"baseline_ridge", accuracies_json(r.baseline)},
                   {"per_cluster", clusters}});
  }
  return out;
}

int run_eval(const DataOptions& o, const FaceEvaluationSettings& settings, bool json) {
  const auto t0 = std::chrono::steady_clock::now();
  const FaceDataset data = o.load();
  const int repeats = settings.repeats;
  ProgressBar bar("evaluating");
  const FaceEvaluation e =
      evaluate_face_model(data, o.trainer(), settings, [&](std::size_t d, std::size_t t) { bar.update(d, t); });
  bar.finish();
  if (json) {
    std::cout << nlohmann::json{{"attribute", o.attribute},
                                {"faces", data.size()},
                                {"repeats", repeats},
                                {"image_split", rows_json(e.image_split)},
                                {"identity_split", rows_json(e.identity_split)},
                                {"seconds", seconds_since(t0)}}
                     .dump(1)
              << "\n";
  } else {
    std::printf("attribute %s, %d labelled faces, %d repeats; ordered test pairs: Kumar |difference| >= 0.5 / >= 1.0, "
                "happiness > neutral\n",
                o.attribute.c_str(), data.size(), repeats);
    print_table("Random half of the faces train, the other half test:", e.image_split);
    print_table("Identity-disjoint halves (no person on both sides):", e.identity_split);
    std::printf("\n%.1f s\n", seconds_since(t0));
  }
  return kExitOk;
}

}  // namespace

void add_face_commands(CLI::App& app, int& exit_code) {
  auto score_options = std::make_shared<ScoreOptions>();
  CLI::App* score = app.add_subcommand("score", "Detect faces and report each face's happiness strength (z-score)");
  score->add_option("--model", score_options->model, "face model (default: the shipped happiness model)");
  score->add_option("--landmarks", score_options->landmarks, "dlib 68-point landmark model");
  score->add_flag("--whole-image-face", score_options->whole_image_face, "treat each image as one pre-cropped face");
  score->add_flag("--json", score_options->json, "one JSON object per image per line");
  score->add_option("images", score_options->images, "photos")->required();
  score->callback([score_options, &exit_code] { exit_code = run_score(*score_options); });

  auto train_options = std::make_shared<DataOptions>();
  auto output = std::make_shared<std::string>();
  CLI::App* train = app.add_subcommand("train-face", "Train a face attribute model on LFW");
  train_options->add_to(*train);
  auto overwrite = std::make_shared<bool>(false);
  train->add_option("-o,--output", *output, "model file to write (.yml)")->required();
  train->add_flag("--overwrite", *overwrite, "replace an existing model file");
  train->callback([train_options, output, overwrite, &exit_code] {
    exit_code = run_train(*train_options, *output, *overwrite);
  });

  auto eval_options = std::make_shared<DataOptions>();
  auto settings = std::make_shared<FaceEvaluationSettings>();
  auto json = std::make_shared<bool>(false);
  CLI::App* eval = app.add_subcommand(
      "eval-face", "Evaluate the face model on held-out LFW pairs (random and identity-disjoint halves)");
  eval_options->add_to(*eval);
  eval->add_option("--repeats", settings->repeats, "random splits averaged")
      ->check(CLI::Range(1, 100))
      ->capture_default_str();
  eval->add_option("--fractions", settings->fractions, "shares of the training pairs used")
      ->check(number_in(1e-6, 1.0))
      ->capture_default_str();
  eval->add_flag("--json", *json, "machine-readable results");
  eval->callback([eval_options, settings, json, &exit_code] { exit_code = run_eval(*eval_options, *settings, *json); });
}

}  // namespace emotune::cli
