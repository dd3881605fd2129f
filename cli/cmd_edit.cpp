// edit, batch, eval-edit: changing how happy faces look, on the command line.
#include <algorithm>
#include <charconv>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <future>
#include <iostream>
#include <memory>
#include <random>
#include <set>
#include <string_view>

#include <nlohmann/json.hpp>
#include <opencv2/imgproc.hpp>

#include "commands.h"
#include "emotune/face/batch_editor.h"
#include "emotune/face/detection_evaluation.h"
#include "emotune/face/edit_evaluation.h"
#include "emotune/face/face_editor.h"
#include "emotune/face/face_training.h"
#include "emotune/face/lfw_dataset.h"
#include "face_json.h"
#include "numeric_options.h"
#include "progress_bar.h"

namespace emotune::cli {
namespace fs = std::filesystem;

namespace {

std::shared_ptr<const FaceModel> load_model(const std::string& option) {
  const std::string path = option.empty() ? default_face_model_path() : option;
  if (path.empty())
    throw std::runtime_error(
        "no face model given and the shipped one (resources/face/happiness.yml) was not found beside "
        "the executable: pass --model FILE or set EMOTUNE_FACE_MODEL");
  return std::make_shared<const FaceModel>(load_face_model(path));
}

LandmarkDetector make_detector(const std::string& landmarks) {
  LandmarkDetectorOptions options;
  options.model_path = landmarks;
  return LandmarkDetector(options);
}

// The face model and the landmark detector, the model read on another core meanwhile.
std::pair<std::shared_ptr<const FaceModel>, LandmarkDetector> load_model_and_detector(const std::string& model,
                                                                                      const std::string& landmarks) {
  std::future<std::shared_ptr<const FaceModel>> reading = std::async(std::launch::async, load_model, model);
  LandmarkDetector detector = make_detector(landmarks);
  return {reading.get(), std::move(detector)};
}

// v to `decimals` places (dividing by a power of ten keeps the JSON short: 0.412, not 0.41200000000000003)
double rounded(double v, int decimals) {
  const double scale = std::pow(10.0, decimals);
  return std::round(v * scale) / scale;
}

// A reached strength to 3 places, null when the editor could not measure it.
nlohmann::json reached_json(const std::optional<double>& reached) {
  return reached ? nlohmann::json(rounded(*reached, 3)) : nlohmann::json(nullptr);
}

// --- edit ----------------------------------------------------------------------------

constexpr const char* kJpegQualityHelp =
    "encode JPEG outputs in full at quality Q (1-100); by default a JPEG input keeps its own coding and only "
    "the blocks the edit changed are encoded again (other inputs: quality 95)";

struct EditOptions {
  std::string input, output, model, landmarks;
  double happiness = 1.0;
  int face = -1;
  int jpeg_quality = 0;  // 0: a JPEG keeps its coding (PhotoWriteSettings::jpeg_quality)
  bool json = false, overwrite = false, force = false;
};

// A face's skip reason for JSON: null when the face was edited.
nlohmann::json skipped_json(const std::string& reason) {
  return reason.empty() ? nlohmann::json(nullptr) : nlohmann::json(reason);
}

int run_edit(const EditOptions& o) {
  nlohmann::json result = {{"file", o.input},   {"output", o.output},
                           {"faces", nlohmann::json::array()}, {"warnings", nlohmann::json::array()},
                           {"error", nullptr}};
  std::string error;
  try {
    // Before any model loads: a pipe given as the photo is refused at once, not waited on.
    check_input_file(o.input);
    check_output_file(o.output, o.overwrite, {o.input});
    if (!is_photo_extension(o.output))
      throw std::runtime_error("'" + o.output + "': unsupported output format (use .jpg, .png, .tif or .webp)");
    auto [model, detector] = load_model_and_detector(o.model, o.landmarks);
    FaceEditor editor = FaceEditor::open(o.input, model, detector);
    editor.set_force(o.force);
    result["warnings"] = editor.photo().warnings;
    if (editor.face_count() == 0) throw std::runtime_error("'" + o.input + "': no face found");
    if (o.face >= editor.face_count())
      throw std::runtime_error("'" + o.input + "': --face " + std::to_string(o.face) + " but only " +
                               std::to_string(editor.face_count()) + " face(s) found (numbered from 0)");
    std::vector<double> deltas(editor.face_count(), o.happiness);
    if (o.face >= 0)
      for (int i = 0; i < editor.face_count(); ++i) deltas[i] = i == o.face ? o.happiness : 0.0;
    PhotoWriteSettings write;
    write.overwrite = o.overwrite;
    write.jpeg_quality = o.jpeg_quality;
    write_photo(o.output, editor.edited_photo(deltas), write);
    for (int i = 0; i < editor.face_count(); ++i) {
      const EditorFace& face = editor.faces()[i];
      result["faces"].push_back({{"box", box_json(face.detected.box)},
                                 {"cluster", face.score.cluster},
                                 {"happiness_before", rounded(face.score.strength, 3)},
                                 {"happiness_requested", rounded(face.score.strength + deltas[i], 3)},
                                 {"happiness_reached", reached_json(editor.reached_strength(i, deltas[i]))},
                                 {"skipped", skipped_json(editor.edits(i) ? std::string() : face.skipped)},
                                 {"moved_landmarks", landmarks_json(editor.edits(i) ? editor.moved_landmarks(i, deltas[i])
                                                                                    : face.detected.landmarks)}});
    }
  } catch (const std::exception& e) {
    error = e.what();
    result["error"] = error;
  }
  if (o.json) std::cout << result.dump() << "\n";
  if (!o.json)
    for (const auto& warning : result["warnings"])
      std::cerr << "emotune edit: warning: '" << o.input << "': " << warning.get<std::string>() << "\n";
  if (!error.empty()) {
    if (!o.json) std::cerr << "emotune edit: " << error << "\n";
    return kExitSomeFailed;
  }
  if (!o.json)
    for (const auto& f : result["faces"]) {
      char reached[32] = "not measured";
      if (!f["happiness_reached"].is_null()) std::snprintf(reached, sizeof reached, "%+.2f", f["happiness_reached"].get<double>());
      std::printf("%s -> %s\tface box %d,%d,%dx%d\thappiness %+.2f -> %+.2f requested, %s reached%s%s\n",
                  o.input.c_str(), o.output.c_str(), f["box"][0].get<int>(), f["box"][1].get<int>(),
                  f["box"][2].get<int>(), f["box"][3].get<int>(), f["happiness_before"].get<double>(),
                  f["happiness_requested"].get<double>(), reached, f["skipped"].is_null() ? "" : "\tleft unedited: ",
                  f["skipped"].is_null() ? "" : f["skipped"].get<std::string>().c_str());
    }
  return kExitOk;
}

// --- batch ---------------------------------------------------------------------------

struct BatchOptions {
  std::string input_dir, output_dir, model, landmarks, report, shard = "0/1";
  double happiness = 1.0;
  bool recursive = false, overwrite = false, force = false;
  int jobs = 1;
  int jpeg_quality = 0;  // as EditOptions
};

// The whole of `text` as a decimal int, or false.
bool parse_int(std::string_view text, int& value) {
  const auto [end, error] = std::from_chars(text.data(), text.data() + text.size(), value);
  return error == std::errc() && end == text.data() + text.size() && !text.empty();
}

void parse_shard(const std::string& text, BatchSettings& settings) {
  const auto slash = text.find('/');
  const bool ok = slash != std::string::npos &&
                  parse_int(std::string_view(text).substr(0, slash), settings.shard_index) &&
                  parse_int(std::string_view(text).substr(slash + 1), settings.shard_count) &&
                  settings.shard_count >= 1 && settings.shard_index >= 0 &&
                  settings.shard_index < settings.shard_count;
  if (!ok) throw CLI::ValidationError("--shard", "expected I/N with 0 <= I < N, e.g. 0/4; got '" + text + "'");
}

nlohmann::json face_results_json(const std::vector<BatchFace>& faces) {
  nlohmann::json out = nlohmann::json::array();
  for (const BatchFace& f : faces)
    out.push_back({{"box", box_json(f.box)},
                   {"happiness_before", rounded(f.happiness_before, 3)},
                   {"happiness_requested", rounded(f.happiness_requested, 3)},
                   {"happiness_reached", reached_json(f.happiness_reached)},
                   {"skipped", skipped_json(f.skipped)}});
  return out;
}

// The report follows the rule of every output, checked before any photo is edited: it
// replaces an existing file only with --overwrite, and never a photo of the batch (input
// or output). A usage error: nothing has been done yet.
void check_report_file(const BatchOptions& o) {
  std::vector<fs::path> batch_files;
  for (const fs::path& input : list_batch_inputs(o.input_dir, o.output_dir, o.recursive)) {
    batch_files.push_back(input);
    batch_files.push_back(batch_output_path(input, o.input_dir, o.output_dir));
  }
  try {
    check_output_file(o.report, o.overwrite, batch_files);
    check_output_file(o.report, true, {o.input_dir, o.output_dir});  // nor one of the folders
  } catch (const FileError& e) {
    throw CLI::ValidationError("--report", e.what());
  }
}

int run_batch_command(const BatchOptions& o) {
  BatchSettings settings;
  settings.delta = o.happiness;
  settings.recursive = o.recursive;
  settings.jobs = o.jobs;
  settings.overwrite = o.overwrite;
  settings.force = o.force;
  settings.write.jpeg_quality = o.jpeg_quality;
  parse_shard(o.shard, settings);
  check_batch(o.input_dir, o.output_dir, settings);
  if (!o.report.empty()) check_report_file(o);
  const auto [model, detector] = load_model_and_detector(o.model, o.landmarks);

  const auto t0 = std::chrono::steady_clock::now();
  ProgressBar bar("batch");
  const BatchReport report = run_batch(o.input_dir, o.output_dir, settings, model, detector,
                                       [&](std::size_t d, std::size_t t) { bar.update(d, t); });
  bar.finish();
  const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();

  for (const BatchItem& item : report.items) {
    if (item.status == BatchStatus::kFailed) std::fprintf(stderr, "emotune batch: failed: %s\n", item.reason.c_str());
    for (const std::string& warning : item.warnings)
      std::fprintf(stderr, "emotune batch: warning: '%s': %s\n", item.input.c_str(), warning.c_str());
  }
  std::fprintf(stderr, "%zu photos: %zu done, %zu skipped, %zu failed in %.1f s (%.1f photos/s)\n",
               report.items.size(), report.count(BatchStatus::kDone), report.count(BatchStatus::kSkipped),
               report.count(BatchStatus::kFailed), seconds, seconds > 0 ? report.items.size() / seconds : 0.0);
  if (!o.report.empty()) {
    nlohmann::json files = nlohmann::json::array();
    for (const BatchItem& item : report.items)
      files.push_back({{"input", item.input.string()},
                       {"output", item.output.string()},
                       {"status", to_string(item.status)},
                       {"faces", item.faces},
                       {"face_results", face_results_json(item.face_results)},
                       {"warnings", item.warnings},
                       {"reason", item.reason.empty() ? nlohmann::json(nullptr) : nlohmann::json(item.reason)}});
    const nlohmann::json doc = {{"input_dir", o.input_dir}, {"output_dir", o.output_dir},
                                {"happiness", o.happiness},  {"shard", o.shard},
                                {"done", report.count(BatchStatus::kDone)},
                                {"skipped", report.count(BatchStatus::kSkipped)},
                                {"failed", report.count(BatchStatus::kFailed)},
                                {"seconds", rounded(seconds, 3)}, {"files", files}};
    const std::string text = doc.dump(2) + "\n";
    write_file_atomically(o.report, text, o.overwrite);
  }
  return report.count(BatchStatus::kFailed) ? kExitSomeFailed : kExitOk;
}


// --- eval-edit -------------------------------------------------------------------------

struct EvalEditOptions {
  std::string lfw, cache, landmarks, sheet, model, save_model;
  double max_gain = EditCalibration{}.max_gain, max_gain_less_happy = EditCalibration{}.max_gain_less_happy;
  double max_shift = -1, texture_weight = -1, regularization = -1;
  int max_steps = EditCalibration{}.max_steps;
  double redetect_from = EditCalibration{}.redetect_from;
  double redetect_from_less_happy = EditCalibration{}.redetect_from_less_happy;
  int limit = 400, jobs = 0, appearance_components = FaceModelTrainer{}.appearance_components;
  std::uint64_t seed = 1;
  bool json = false, overwrite = false;
};

// The figures of `f` as eval-edit reports them, rounded.
nlohmann::json fidelity_json(const FidelitySummary& f) {
  nlohmann::json per_delta = nlohmann::json::array();
  for (const DeltaFidelity& row : f.per_delta)
    per_delta.push_back({{"delta", row.delta},
                         {"median_achieved_over_requested", rounded(row.median_achieved_over_requested, 3)},
                         {"median_intended_over_requested", rounded(row.median_intended_over_requested, 3)},
                         {"median_landmark_error", rounded(row.median_landmark_error, 4)},
                         {"median_gain", rounded(row.median_gain, 3)}});
  return {{"measured", f.measured},
          {"sign_agreement", rounded(f.sign_agreement, 4)},
          {"median_achieved_over_requested", rounded(f.median_achieved_over_requested, 3)},
          {"median_intended_over_requested", rounded(f.median_intended_over_requested, 3)},
          {"monotonic", rounded(f.monotonic, 4)},
          {"median_landmark_error", rounded(f.median_landmark_error, 4)},
          {"nearby_agreement", rounded(f.nearby_agreement, 4)},
          {"per_delta", per_delta}};
}

void print_fidelity(const char* title, const nlohmann::json& f) {
  std::printf("%s\n", title);
  std::printf("  sign of achieved change = sign of D: %.1f %%\n", 100.0 * f["sign_agreement"].get<double>());
  std::printf("  median achieved / requested:         %.3f\n", f["median_achieved_over_requested"].get<double>());
  std::printf("  (the targeted landmarks alone:       %.3f)\n", f["median_intended_over_requested"].get<double>());
  std::printf("  monotonic in D (-2 < -1 < 0 < 1 < 2): %.1f %%\n", 100.0 * f["monotonic"].get<double>());
  std::printf("  median landmark error / eye distance: %.4f\n", f["median_landmark_error"].get<double>());
  std::printf("  (the editor's nearby re-detection finds the ruler's box: %.2f %% of the edits)\n",
              100.0 * f["nearby_agreement"].get<double>());
  for (const auto& row : f["per_delta"])
    std::printf("  D = %+.0f: median ratio %.3f, landmark error %.4f, gain %.2f\n", row["delta"].get<double>(),
                row["median_achieved_over_requested"].get<double>(), row["median_landmark_error"].get<double>(),
                row["median_gain"].get<double>());
}

cv::Mat sheet_cell(const cv::Mat& image, const cv::Rect& box, int size) {
  const int side = static_cast<int>(std::max(box.width, box.height) * 1.5);
  const cv::Point centre = (box.tl() + box.br()) / 2;
  cv::Rect crop(centre.x - side / 2, centre.y - side / 2, side, side);
  crop &= cv::Rect(cv::Point(0, 0), image.size());
  cv::Mat cell;
  cv::resize(image(crop), cell, cv::Size(size, size), 0, 0, cv::INTER_AREA);
  if (cell.channels() == 1) cv::cvtColor(cell, cell, cv::COLOR_GRAY2BGR);
  return cell;
}

void configure(FaceEditor& editor, const EvalEditOptions& o) {
  EditCalibration calibration = editor.calibration();
  calibration.max_gain = o.max_gain;
  calibration.max_gain_less_happy = o.max_gain_less_happy;
  calibration.max_steps = o.max_steps;
  calibration.redetect_from = o.redetect_from;
  calibration.redetect_from_less_happy = o.redetect_from_less_happy;
  editor.set_calibration(calibration);
  if (o.max_shift >= 0) editor.set_max_shift(o.max_shift);
  if (o.texture_weight >= 0) editor.set_texture_weight(o.texture_weight);
  if (o.regularization >= 0) {
    FlowWarpSettings warp = editor.warp_settings();
    warp.spline_regularization = o.regularization;
    editor.set_warp_settings(warp);
  }
}

int run_eval_edit(const EvalEditOptions& o) {
  // Outputs checked before the work (the run takes minutes): new files, or --overwrite.
  if (!o.save_model.empty()) check_output_file(o.save_model, o.overwrite, {o.model});
  if (!o.sheet.empty()) {
    check_output_file(o.sheet, o.overwrite, {o.model, o.save_model});
    if (!is_photo_extension(o.sheet))
      throw std::runtime_error("'" + o.sheet + "': unsupported format for --sheet (use .png or .jpg)");
  }
  const auto t0 = std::chrono::steady_clock::now();
  const std::string images = (fs::path(o.lfw) / "images").string();
  const std::vector<std::string> files = list_lfw_images(o.lfw);
  const auto smiling = read_kumar_attribute((fs::path(o.lfw) / "kumar_attributes_subset.tsv").string(), "Smiling");
  const auto expressions = read_expressions((fs::path(o.lfw) / "expressions.csv").string());
  const LandmarkDetector detector = make_detector(o.landmarks);
  ProgressBar landmark_bar("landmarks");
  const LandmarkCache cache =
      cached_landmarks(images, files, o.cache.empty() ? default_landmark_cache_path(images) : o.cache, detector,
                       o.jobs, [&](std::size_t d, std::size_t t) { landmark_bar.update(d, t); });
  landmark_bar.finish();
  const FaceDataset data = make_face_dataset(cache, smiling, expressions);

  // Identity-disjoint halves: a seeded shuffle of the people, the first half trains.
  std::vector<std::string> people(data.persons.begin(), data.persons.end());
  std::sort(people.begin(), people.end());
  people.erase(std::unique(people.begin(), people.end()), people.end());
  std::shuffle(people.begin(), people.end(), std::mt19937_64(o.seed));
  const std::set<std::string> training_people(people.begin(), people.begin() + people.size() / 2);
  std::vector<int> train_rows, test_rows;
  for (int i = 0; i < data.size(); ++i)
    (training_people.count(data.persons[i]) ? train_rows : test_rows).push_back(i);
  std::fprintf(stderr, "training on %zu faces of %zu people; testing edits on the other %zu people's faces\n",
               train_rows.size(), training_people.size(), people.size() - training_people.size());
  // --model: a model trained before on the same training half (eval-edit --save-model).
  FaceModelTrainer trainer;
  trainer.appearance_components = o.appearance_components;
  const auto model = o.model.empty() ? std::make_shared<const FaceModel>(trainer.train(data, train_rows))
                                     : load_model(o.model);
  if (!o.save_model.empty()) save_face_model(o.save_model, *model);

  // An evenly spaced sample of the test half, at most `limit` faces.
  std::vector<int> sample;
  const std::size_t n = std::min<std::size_t>(test_rows.size(), static_cast<std::size_t>(std::max(o.limit, 1)));
  for (std::size_t k = 0; k < n; ++k) sample.push_back(test_rows[k * test_rows.size() / n]);
  std::unordered_map<std::string, const LandmarkRecord*> records;
  for (std::size_t i = 0; i < cache.files.size(); ++i) records[cache.files[i]] = &cache.records[i];
  std::vector<FidelityTestFace> test_faces;
  for (int row : sample) {
    const LandmarkRecord& record = *records.at(data.files[row]);
    test_faces.push_back({fs::path(images) / data.files[row], DetectedFace{record.box, record.landmarks, 0.0}});
  }

  ProgressBar bar("edits");
  const EditFidelity fidelity = evaluate_edit_fidelity(
      test_faces, model, detector, [&o](FaceEditor& editor) { configure(editor, o); }, o.jobs,
      [&](std::size_t d, std::size_t t) { bar.update(d, t); });
  bar.finish();
  for (const std::string& failure : fidelity.failures) std::fprintf(stderr, "%s\n", failure.c_str());

  nlohmann::json summary = fidelity_json(fidelity.closed_loop);
  const std::size_t measured = fidelity.closed_loop.measured;
  summary["test_faces"] = fidelity.test_faces;
  summary["lost"] = fidelity.test_faces - measured;
  summary["open_loop"] = fidelity_json(fidelity.open_loop);
  summary["seconds"] = rounded(std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count(), 1);
  if (o.json) {
    std::cout << summary.dump(2) << "\n";
  } else {
    std::printf("Edit fidelity on %zu identity-disjoint test faces (%zu re-detected after all eight edits)\n",
                sample.size(), measured);
    print_fidelity("closed loop (the editor's default: gain calibrated with the shape predictor)", summary);
    print_fidelity("open loop (calibration off: the model's displacement as it is)", summary["open_loop"]);
  }

  if (!o.sheet.empty()) {
    // 20 test faces, each as the triple D = -2, 0, +2, five triples per row.
    const int cell = 128, per_row = 5, count = std::min<int>(20, static_cast<int>(sample.size()));
    cv::Mat sheet(((count + per_row - 1) / per_row) * cell, per_row * 3 * cell + (per_row - 1) * 8, CV_8UC3,
                  cv::Scalar::all(255));
    for (int k = 0; k < count; ++k) {
      const std::string& file = data.files[sample[k]];
      const LandmarkRecord& record = *records.at(file);
      FaceEditor editor(read_photo(fs::path(images) / file), model, {DetectedFace{record.box, record.landmarks, 0.0}},
                        detector);
      configure(editor, o);
      const double deltas[3] = {-2.0, 0.0, 2.0};
      for (int j = 0; j < 3; ++j) {
        const int x = (k % per_row) * (3 * cell + 8) + j * cell, y = (k / per_row) * cell;
        sheet_cell(editor.render({deltas[j]}), record.box, cell).copyTo(sheet(cv::Rect(x, y, cell, cell)));
      }
    }
    Photo sheet_photo;
    sheet_photo.pixels = sheet;
    write_photo(o.sheet, sheet_photo, PhotoWriteSettings{95, 95, 9, o.overwrite});
    std::fprintf(stderr, "wrote %s (each triple: D = -2, 0, +2)\n", o.sheet.c_str());
  }
  return kExitOk;
}

void add_eval_edit_command(CLI::App& app, int& exit_code) {
  auto o = std::make_shared<EvalEditOptions>();
  CLI::App* cmd = app.add_subcommand(
      "eval-edit", "Measure edit fidelity on LFW: train on half of the people, edit the other half's faces "
                   "by D = -2, -1, +1, +2, re-detect and re-score them");
  cmd->add_option("--lfw", o->lfw, "LFW folder (images/, kumar_attributes_subset.tsv, expressions.csv)")->required();
  cmd->add_option("--limit", o->limit, "test faces to edit (evenly spaced over the test half)")
      ->check(integer_in(1, 1000000))
      ->capture_default_str();
  cmd->add_option("--seed", o->seed, "seed of the identity split")->check(unsigned_integer())->capture_default_str();
  cmd->add_option("--cache", o->cache, "landmark cache file (default: as train-face)");
  cmd->add_option("--landmarks", o->landmarks, "dlib 68-point landmark model");
  cmd->add_option("--jobs", o->jobs, "threads (0: all cores)")->check(integer_in(0, kMaxJobs))->capture_default_str();
  cmd->add_option("--model", o->model, "use this model (trained on the same training half) instead of training");
  cmd->add_option("--save-model", o->save_model, "save the model trained on the training half");
  cmd->add_option("--max-gain", o->max_gain, "the editor's largest calibration gain for D > 0 (EditCalibration)")
      ->check(number_in(0, 100))
      ->capture_default_str();
  cmd->add_option("--max-gain-less-happy", o->max_gain_less_happy,
                  "the editor's largest calibration gain for D < 0 (EditCalibration)")
      ->check(number_in(0, 100))
      ->capture_default_str();
  cmd->add_option("--max-steps", o->max_steps, "the editor's re-fits per calibrated change (EditCalibration)")
      ->check(integer_in(0, 100))
      ->capture_default_str();
  cmd->add_option("--redetect-from", o->redetect_from,
                  "nodes |n| >= this get the HOG detector's final check, D > 0 (EditCalibration; 0: none)")
      ->check(number_in(0, 100))
      ->capture_default_str();
  cmd->add_option("--redetect-from-less-happy", o->redetect_from_less_happy,
                  "the same for D < 0 (EditCalibration; 0: none)")
      ->check(number_in(0, 100))
      ->capture_default_str();
  cmd->add_option("--max-shift", o->max_shift, "the editor's shift bound in eye distances (default: the editor's)")
      ->check(number_in(0.001, 100));
  cmd->add_option("--texture-weight", o->texture_weight,
                  "the editor's weight on the model's mouth texture change (default: the editor's; 0: geometry only)")
      ->check(number_in(0, 100));
  cmd->add_option("--spline-regularization", o->regularization,
                  "the warp's thin-plate spline smoothing (default: FlowWarpSettings')")
      ->check(number_in(0, 1e9));
  cmd->add_option("--appearance-components", o->appearance_components,
                  "mouth-appearance components of the trained model (0: landmarks only)")
      ->check(integer_in(0, 200))
      ->capture_default_str();
  cmd->add_option("--sheet", o->sheet, "also write a before/after sheet of 20 test faces (PNG)");
  cmd->add_flag("--json", o->json, "machine-readable results");
  cmd->add_flag("--overwrite", o->overwrite, "replace an existing --sheet or --save-model file");
  cmd->callback([o, &exit_code] { exit_code = run_eval_edit(*o); });
}

// --- eval-detect -----------------------------------------------------------------------

struct EvalDetectOptions {
  std::string lfw, landmarks, model;
  DetectionEvaluationSettings settings;
  bool json = false, first_pass_only = false;
};

int run_eval_detect(const EvalDetectOptions& o) {
  const auto t0 = std::chrono::steady_clock::now();
  const std::vector<std::string> files = list_lfw_images(o.lfw);
  LandmarkDetectorOptions options;
  options.model_path = o.landmarks;
  if (o.first_pass_only) options.small_face = 0, options.padded_pass = false;
  const LandmarkDetector detector(options);
  const auto model = load_model(o.model);
  ProgressBar bar("photos");
  const DetectionEvaluation e = evaluate_detection((fs::path(o.lfw) / "images").string(), files, detector, model,
                                                   o.settings, [&](std::size_t d, std::size_t t) { bar.update(d, t); });
  bar.finish();
  const auto rate = [&](int count) { return e.photos ? rounded(static_cast<double>(count) / e.photos, 4) : 0.0; };
  nlohmann::json widths = nlohmann::json::array();
  for (std::size_t w = 0; w < o.settings.face_widths.size(); ++w)
    widths.push_back({{"face_width", o.settings.face_widths[w]}, {"found", rate(e.found_at_width[w])}});
  nlohmann::json covered = nlohmann::json::array();
  for (int k = 0; k < kOccluderCount; ++k)
    covered.push_back({{"cover", to_string(static_cast<Occluder>(k))},
                       {"still_detected", rate(e.covered[k])},
                       {"left_alone_of_detected", e.covered[k] ? rounded(static_cast<double>(e.covered_skipped[k]) / e.covered[k], 4) : 0.0}});
  const nlohmann::json summary = {
      {"photos", e.photos},
      {"on_canvas", widths},
      {"tight_crops_found", rate(e.crops_found)},
      {"skipped_unoccluded", rate(e.skipped_unoccluded)},
      {"covered", covered},
      {"sharpness_ratio_median", rounded(e.sharpness_median, 3)},
      {"sharpness_ratio_p5", rounded(e.sharpness_p5, 3)},
      {"seconds", rounded(std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count(), 1)}};
  if (o.json) {
    std::cout << summary.dump(2) << "\n";
    return kExitOk;
  }
  std::printf("Detection on %d LFW photos whose face is found as they are\n", e.photos);
  for (const auto& w : widths)
    std::printf("  shrunk to a %d px face on a canvas 3x the photo: %.1f %% found\n", w["face_width"].get<int>(),
                100.0 * w["found"].get<double>());
  std::printf("  tight crops (%.1f-%.1fx the box, shown at %d-%d px): %.1f %% found\n", o.settings.crop_least,
              o.settings.crop_most, o.settings.crop_side_least, o.settings.crop_side_most,
              100.0 * summary["tight_crops_found"].get<double>());
  std::printf("  left alone as they are (no cover): %.2f %%\n", 100.0 * summary["skipped_unoccluded"].get<double>());
  for (const auto& c : covered)
    std::printf("  mouth covered by a %s: %.1f %% still detected, %.1f %% of those left alone\n",
                c["cover"].get<std::string>().c_str(), 100.0 * c["still_detected"].get<double>(),
                100.0 * c["left_alone_of_detected"].get<double>());
  std::printf("  sharpness of the edited region at D = %+.1f (Laplacian variance after / before): median %.3f, 5th percentile %.3f\n",
              o.settings.delta, e.sharpness_median, e.sharpness_p5);
  return kExitOk;
}

void add_eval_detect_command(CLI::App& app, int& exit_code) {
  auto o = std::make_shared<EvalDetectOptions>();
  CLI::App* cmd = app.add_subcommand(
      "eval-detect", "Measure detection on LFW photos made small, tightly cropped or with the mouth covered, "
                     "which faces the editor leaves alone, and how sharp an edited face stays");
  cmd->add_option("--lfw", o->lfw, "LFW folder (images/)")->required();
  cmd->add_option("--limit", o->settings.limit, "photos (evenly spaced over the sorted list)")->capture_default_str();
  cmd->add_option("--seed", o->settings.seed, "seed of the canvas positions and crop sizes")->capture_default_str();
  cmd->add_option("--happiness", o->settings.delta, "the edit whose sharpness is measured")->capture_default_str();
  cmd->add_option("--landmarks", o->landmarks, "dlib 68-point landmark model");
  cmd->add_option("--model", o->model, "face model (default: the shipped happiness model)");
  cmd->add_option("--jobs", o->settings.jobs, "threads (0: all cores)")->capture_default_str();
  cmd->add_flag("--first-pass-only", o->first_pass_only, "the detector without its small-face and padded passes");
  cmd->add_flag("--json", o->json, "machine-readable results");
  cmd->callback([o, &exit_code] { exit_code = run_eval_detect(*o); });
}

}  // namespace

void add_edit_commands(CLI::App& app, int& exit_code) {
  auto edit_options = std::make_shared<EditOptions>();
  CLI::App* edit = app.add_subcommand("edit", "Change how happy the faces in one photo look");
  edit->add_option("input", edit_options->input, "photo to edit (JPEG, PNG, TIFF, WebP)")->required();
  edit->add_option("-o,--output", edit_options->output, "edited photo to write (format from its extension)")
      ->required();
  edit->add_option("--happiness", edit_options->happiness,
                   "change of strength in cluster standard deviations, from -3 to +3 (+1 = one step happier)")
      ->check(number_in(-kMaxHappinessChange, kMaxHappinessChange))
      ->capture_default_str();
  edit->add_option("--face", edit_options->face, "edit only face N (0 = first in the JSON 'faces' list)")
      ->check(integer_in(0, 100000));
  edit->add_option("--model", edit_options->model, "face model (default: the shipped happiness model)");
  edit->add_option("--landmarks", edit_options->landmarks, "dlib 68-point landmark model");
  edit->add_flag("--json", edit_options->json, "print the result as one JSON object");
  edit->add_flag("--overwrite", edit_options->overwrite, "replace an existing output");
  edit->add_flag("--force", edit_options->force,
                 "also edit faces left alone by default (too small, partial, mouth covered: JSON 'skipped')");
  edit->add_option("--jpeg-quality", edit_options->jpeg_quality, kJpegQualityHelp)->check(CLI::Range(1, 100));
  edit->callback([edit_options, &exit_code] { exit_code = run_edit(*edit_options); });

  auto batch_options = std::make_shared<BatchOptions>();
  CLI::App* batch = app.add_subcommand("batch", "Change how happy the faces look in every photo of a folder");
  batch->add_option("input_dir", batch_options->input_dir, "folder of photos")->required();
  batch->add_option("output_dir", batch_options->output_dir, "folder for the edited photos (same structure)")
      ->required();
  batch->add_option("--happiness", batch_options->happiness, "change of strength for every face, from -3 to +3")
      ->check(number_in(-kMaxHappinessChange, kMaxHappinessChange))
      ->capture_default_str();
  batch->add_flag("--recursive", batch_options->recursive, "include subfolders (mirrored in OUT_DIR)");
  batch->add_option("--jobs", batch_options->jobs, "photos edited at once (0: one per core)")
      ->check(integer_in(0, kMaxJobs))
      ->capture_default_str();
  batch->add_option("--shard", batch_options->shard,
                    "edit only part I of N (0 <= I < N) of the sorted photo list, for spreading a batch "
                    "over machines")
      ->capture_default_str();
  batch->add_option("--report", batch_options->report,
                    "write a JSON report of every photo to FILE (a new file; an existing one only with --overwrite)");
  batch->add_option("--model", batch_options->model, "face model (default: the shipped happiness model)");
  batch->add_option("--landmarks", batch_options->landmarks, "dlib 68-point landmark model");
  batch->add_flag("--overwrite", batch_options->overwrite,
                  "replace existing outputs and report (default: skip existing outputs); inputs are never replaced");
  batch->add_flag("--force", batch_options->force,
                  "also edit faces left alone by default (too small, partial, mouth covered: report 'skipped')");
  batch->add_option("--jpeg-quality", batch_options->jpeg_quality, kJpegQualityHelp)->check(CLI::Range(1, 100));
  batch->callback([batch_options, &exit_code] { exit_code = run_batch_command(*batch_options); });

  add_eval_edit_command(app, exit_code);
  add_eval_detect_command(app, exit_code);
}

}  // namespace emotune::cli
