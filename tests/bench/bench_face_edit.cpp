// Face editing speed: the slider update (landmarks cached) at 1 and 12 MP, the two flow
// interpolators, one `emotune edit` of an LFW photo from decode to encode, and batches.
// Figures go into docs/BENCHMARKS.md ("Face editing") with the command that made them.
#include <benchmark/benchmark.h>
#include <opencv2/core/utility.hpp>
#include <opencv2/imgproc.hpp>

#include <filesystem>

#include "emotune/core/process_memory.h"
#include "emotune/face/batch_editor.h"
#include "emotune/face/face_editor.h"
#include "face/face_edit_support.h"

namespace fs = std::filesystem;
using namespace emotune;

namespace {

// The shipped model when there is one, else the synthetic one of the tests (the same
// amount of work per slider update: one MLP evaluation, one warp).
std::shared_ptr<const FaceModel> bench_model() {
  static const std::shared_ptr<const FaceModel> model = [] {
    const std::string shipped = default_face_model_path();
    if (!shipped.empty() && fs::exists(shipped)) return std::make_shared<const FaceModel>(load_face_model(shipped));
    return std::make_shared<const FaceModel>(test::synthetic_smile_model());
  }();
  return model;
}

// The sample photo scaled so that the whole picture has `megapixels`, on a 4:3 canvas
// (the face keeps its share of the picture: a portrait), with its face.
struct ScaledSample {
  Photo photo;
  DetectedFace face;
};

ScaledSample scaled_sample(double megapixels) {
  const cv::Mat sample = test::astronaut_image();
  const int height = static_cast<int>(std::sqrt(megapixels * 1e6 * 3.0 / 4.0));
  const int width = height * 4 / 3;
  const double scale = static_cast<double>(height) / sample.rows;
  ScaledSample s;
  s.photo.pixels = cv::Mat(height, width, CV_8UC3, cv::Scalar(200, 190, 180));
  cv::Mat scaled;
  cv::resize(sample, scaled, cv::Size(height, height), 0, 0, cv::INTER_LINEAR);
  const int left = (width - height) / 2;
  scaled.copyTo(s.photo.pixels(cv::Rect(left, 0, height, height)));
  s.face.landmarks = test::astronaut_landmarks();
  for (auto& p : s.face.landmarks) p = cv::Point2f(static_cast<float>(p.x * scale + left), static_cast<float>(p.y * scale));
  s.face.box = cv::boundingRect(std::vector<cv::Point2f>(s.face.landmarks.begin(), s.face.landmarks.end()));
  return s;
}

// The editor of a scaled sample: closed loop when the landmark model is there (the
// detector's fit verifies edits), else open loop.
FaceEditor sample_editor(ScaledSample s) {
  if (test::landmark_model().empty()) return FaceEditor(std::move(s.photo), bench_model(), {s.face});
  static const LandmarkDetector verifier;
  s.face.landmarks = verifier.fit(s.photo.pixels, s.face.box);  // the predictor's own landmarks
  return FaceEditor(std::move(s.photo), bench_model(), {s.face}, verifier);
}

// A slider update once the gains of its nodes are calibrated (the first visit to a node
// costs BM_CalibrateNode once); `draft`: while the slider is dragged (bilinear resampling).
void slider_updates(benchmark::State& state, bool draft) {
  cv::setNumThreads(1);
  const FaceEditor editor = sample_editor(scaled_sample(static_cast<double>(state.range(0))));
  double delta = 0.5;
  cv::Mat preview;  // reused between updates, as a GUI keeps its preview buffer
  editor.render_into({1.0}, preview, draft);
  editor.render_into({delta}, preview, draft);
  for (auto _ : state) {
    delta = delta == 0.5 ? 1.0 : 0.5;  // a slider moving between two values
    editor.render_into({delta}, preview, draft);
    benchmark::DoNotOptimize(preview.data);
  }
  state.SetLabel(std::to_string(editor.photo().pixels.cols) + "x" + std::to_string(editor.photo().pixels.rows) +
                 (editor.can_verify() ? ", closed loop" : ", open loop (no landmark model)"));
}
void BM_SliderUpdate(benchmark::State& state) { slider_updates(state, false); }
void BM_SliderDrag(benchmark::State& state) { slider_updates(state, true); }
BENCHMARK(BM_SliderUpdate)->Arg(1)->Arg(12)->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK(BM_SliderDrag)->Arg(1)->Arg(12)->Unit(benchmark::kMillisecond)->UseRealTime();

// Calibrating one node of a face's gain curve (a fresh editor each time; its
// construction is not timed): the node 1 (args 1, 12: megapixels) or, with a second arg
// 2, the node 2, which ends with the full detector's check on the whole photo
// (EditCalibration::redetect_from). Counter: the gain found.
void BM_CalibrateNode(benchmark::State& state) {
  cv::setNumThreads(1);
  if (test::landmark_model().empty()) {
    state.SkipWithError("SKIPPED: needs the dlib landmark model");
    return;
  }
  const ScaledSample s = scaled_sample(static_cast<double>(state.range(0)));
  double gain = 0;
  for (auto _ : state) {
    state.PauseTiming();
    const FaceEditor editor = sample_editor(s);
    state.ResumeTiming();
    gain = editor.calibrate(0, static_cast<double>(state.range(1)));
  }
  state.counters["gain"] = gain;
}
BENCHMARK(BM_CalibrateNode)->Args({1, 1})->Args({12, 1})->Args({1, 2})->Args({12, 2})->Unit(benchmark::kMillisecond)->UseRealTime();

// The coarse flow alone, per interpolator, on the 1 MP sample; counters: the flow's error
// at the moved points (pixels) and its smallest Jacobian determinant.
void BM_CoarseFlow(benchmark::State& state) {
  cv::setNumThreads(1);
  const ScaledSample s = scaled_sample(1.0);
  const Landmarks moved = test::synthetic_smile(s.face.landmarks, 2.0);
  const FaceWarp warp = landmark_warp(s.face.landmarks, moved, s.photo.pixels.size());
  FlowWarpSettings settings;
  settings.interpolator = state.range(0) == 0 ? FlowInterpolator::kThinPlateSpline : FlowInterpolator::kEdgeAware;
  settings.min_jacobian = -1e9;  // no damping: measure the interpolator itself
  cv::Mat coarse;
  for (auto _ : state) {
    coarse = coarse_backward_flow(warp, s.photo.pixels.size(), settings, s.photo.pixels);
    benchmark::DoNotOptimize(coarse.data);
  }
  const cv::Mat flow = dense_flow(coarse, warp.region.size());
  double error = 0;
  int moved_points = 0;
  for (std::size_t i = 0; i < warp.target.size(); ++i) {
    const cv::Point2f want = warp.source[i] - warp.target[i];
    if (want.x == 0 && want.y == 0) continue;
    const cv::Point2f t = warp.target[i] - cv::Point2f(warp.region.tl());
    const cv::Vec2f got = flow.at<cv::Vec2f>(cvRound(t.y), cvRound(t.x));
    error += std::hypot(got[0] - want.x, got[1] - want.y);
    ++moved_points;
  }
  state.counters["point_error_px"] = error / std::max(moved_points, 1);
  state.counters["min_jacobian"] = min_flow_jacobian(flow);
  state.SetLabel(state.range(0) == 0 ? "thin-plate spline" : "edge-aware (EPIC)");
}
BENCHMARK(BM_CoarseFlow)->Arg(0)->Arg(1)->Unit(benchmark::kMillisecond)->UseRealTime();

// `emotune edit` minus start-up: decode, detect, score, warp, encode one LFW photo
// (250x250 JPEG) with a loaded model and detector.
fs::path lfw_photo() {
  const fs::path data = test::shared_data_dir();
  const fs::path lfw = data.empty() ? fs::path() : data / "lfw" / "images" / "Aaron_Eckhart" / "Aaron_Eckhart_0001.jpg";
  return !lfw.empty() && fs::exists(lfw) ? lfw : fs::path();
}

void BM_EditLfwPhoto(benchmark::State& state) {
  cv::setNumThreads(1);
  const fs::path photo = lfw_photo();
  if (photo.empty() || test::landmark_model().empty()) {
    state.SkipWithError("SKIPPED: needs ../shared/data/lfw and the dlib landmark model");
    return;
  }
  LandmarkDetector detector;
  detector.detect(read_photo(photo).pixels);  // builds the HOG detector (start-up, not timed)
  const auto model = bench_model();
  for (auto _ : state) {
    const FaceEditor editor = FaceEditor::open(photo, model, detector);
    const std::vector<unsigned char> encoded =
        encode_photo(editor.edited_photo(std::vector<double>(editor.face_count(), 1.0)), ".jpg");
    benchmark::DoNotOptimize(encoded.data());
  }
}
BENCHMARK(BM_EditLfwPhoto)->Unit(benchmark::kMillisecond)->UseRealTime();

// Where an LFW photo's time goes, stage by stage (one thread, 50 photos in turn): 0 read
// (file, decode, metadata), 1 detect (HOG detection and shape predictor), 2 shape predictor
// alone on the found box, 3 FaceEditor from the found face (score) plus the edit (calibration
// and warp), 4 encode as JPEG with the metadata. Together about BM_EditLfwPhoto. And 5:
// the closed loop's re-detection, the HOG detector around the found box only
// (LandmarkDetector::boxes_nearby: no shape predictor), against stage 1's whole scan.
void BM_LfwStage(benchmark::State& state) {
  cv::setNumThreads(1);
  if (lfw_photo().empty() || test::landmark_model().empty()) {
    state.SkipWithError("SKIPPED: needs ../shared/data/lfw and the dlib landmark model");
    return;
  }
  std::vector<Photo> photos;
  std::vector<fs::path> files;
  LandmarkDetector detector;
  std::vector<DetectedFace> faces;
  for (const auto& person : fs::directory_iterator(lfw_photo().parent_path().parent_path())) {
    const fs::path file = person.path() / (person.path().filename().string() + "_0001.jpg");
    Photo photo = read_photo(file);
    const std::vector<DetectedFace> found = detector.detect(photo.pixels);
    if (found.empty()) continue;
    files.push_back(file);
    photos.push_back(std::move(photo));
    faces.push_back(found[0]);
    if (photos.size() == 50) break;
  }
  const auto model = bench_model();
  std::size_t i = 0;
  for (auto _ : state) {
    const std::size_t k = i++ % photos.size();
    switch (state.range(0)) {
      case 0: benchmark::DoNotOptimize(read_photo(files[k]).pixels.data); break;
      case 1: benchmark::DoNotOptimize(detector.detect(photos[k].pixels).size()); break;
      case 2: benchmark::DoNotOptimize(detector.fit(photos[k].pixels, faces[k].box)[0].x); break;
      case 3: {
        const FaceEditor editor(photos[k], model, {faces[k]}, detector);
        benchmark::DoNotOptimize(editor.render(1.0).data);
        break;
      }
      case 4: benchmark::DoNotOptimize(encode_photo(photos[k], ".jpg").data()); break;
      default: benchmark::DoNotOptimize(detector.boxes_nearby(photos[k].pixels, faces[k].box).size()); break;
    }
  }
  const char* names[] = {"read", "detect", "shape predictor", "score + edit", "encode", "HOG around the box"};
  state.SetLabel(names[std::min<int64_t>(state.range(0), 5)]);
}
BENCHMARK(BM_LfwStage)->DenseRange(0, 5)->Unit(benchmark::kMillisecond)->UseRealTime();

// A batch with 2 jobs: 200 LFW photos (arg 0) or 10 generated 12 MP JPEG portraits
// (arg 12); items_per_second is photos per second. Outputs are rewritten each iteration.
void BM_Batch(benchmark::State& state) {
  cv::setNumThreads(1);
  const bool big = state.range(0) == 12;
  if (test::landmark_model().empty() || (!big && lfw_photo().empty())) {
    state.SkipWithError("SKIPPED: needs ../shared/data/lfw and the dlib landmark model");
    return;
  }
  const fs::path root = fs::temp_directory_path() / ("emotune_bench_batch_" + std::to_string(state.range(0)));
  fs::remove_all(root);
  fs::create_directories(root / "in");
  std::size_t photos = 0;
  if (big) {
    const ScaledSample s = scaled_sample(12.0);
    for (int i = 0; i < 10; ++i, ++photos) write_photo(root / "in" / ("portrait_" + std::to_string(i) + ".jpg"), s.photo);
  } else {
    for (const auto& person : fs::directory_iterator(lfw_photo().parent_path().parent_path())) {
      for (const auto& f : fs::directory_iterator(person.path())) {
        fs::copy_file(f.path(), root / "in" / f.path().filename());
        if (++photos == 200) break;
      }
      if (photos == 200) break;
    }
  }
  BatchSettings settings;
  settings.jobs = 2;
  settings.overwrite = true;
  LandmarkDetector detector;
  std::size_t failed = 0;
  for (auto _ : state) {
    const BatchReport report = run_batch(root / "in", root / "out", settings, bench_model(), detector);
    failed = report.count(BatchStatus::kFailed);
  }
  state.SetItemsProcessed(static_cast<std::int64_t>(state.iterations() * photos));
  state.counters["failed"] = static_cast<double>(failed);  // photos without a detected face
  state.SetLabel(big ? "10 x 12 MP JPEG" : "200 LFW JPEGs");
  fs::remove_all(root);
}
BENCHMARK(BM_Batch)->Arg(0)->Arg(12)->Unit(benchmark::kMillisecond)->UseRealTime()->Iterations(2);

}  // namespace

// As the programs do (emotune/core/process_memory.h).
int main(int argc, char** argv) {
  emotune::reuse_freed_memory();
  benchmark::Initialize(&argc, argv);
  if (benchmark::ReportUnrecognizedArguments(argc, argv)) return 1;
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  return 0;
}
