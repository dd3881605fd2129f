#include "emotune/face/landmark_cache.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <functional>
#include <mutex>
#include <unordered_map>
#include <unordered_set>

#include <sstream>

#include <dlib/base64.h>
#include <opencv2/imgcodecs.hpp>

#include "emotune/core/model_io.h"
#include "emotune/face/mouth_appearance.h"

namespace emotune {
namespace fs = std::filesystem;

namespace {
constexpr const char* kCacheFormat = "emotune-landmark-cache";
// Mouth crops were added as optional fields, so readers from before them still read the
// landmarks of a newer cache (and a newer reader adds the crops an older cache lacks).
constexpr int kCacheVersion = 1;
// Per record row: found, faces_detected, box x y w h, then 68 x (x, y).
constexpr int kRecordWidth = 6 + 2 * kLandmarkCount;

LandmarkRecord detect_centre_face(LandmarkDetector& detector, const std::string& path) {
  LandmarkRecord record;
  const cv::Mat image = cv::imread(path, cv::IMREAD_GRAYSCALE);
  if (image.empty()) return record;
  const std::vector<DetectedFace> faces = detector.detect(image);
  record.faces_detected = static_cast<int>(faces.size());
  if (faces.empty()) return record;
  // LFW centres the labelled person; other faces in the picture are bystanders.
  const cv::Point2d centre(image.cols / 2.0, image.rows / 2.0);
  const auto distance = [&](const DetectedFace& f) {
    const cv::Point2d c(f.box.x + f.box.width / 2.0, f.box.y + f.box.height / 2.0);
    return cv::norm(c - centre);
  };
  const DetectedFace* best = &faces.front();
  for (const auto& f : faces)
    if (distance(f) < distance(*best)) best = &f;
  try {
    record.mouth_patch = mouth_patch(image, best->landmarks);
  } catch (const InvalidArgument&) {
    return record;  // no usable mouth: counted as a miss
  }
  record.found = true;
  record.box = best->box;
  record.landmarks = best->landmarks;
  return record;
}

// Crops the mouth of a face found before (older caches), from the image read again.
void add_mouth_patch(LandmarkRecord& record, const std::string& path) {
  const cv::Mat image = cv::imread(path, cv::IMREAD_GRAYSCALE);
  try {
    if (!image.empty()) record.mouth_patch = mouth_patch(image, record.landmarks);
  } catch (const InvalidArgument&) {
  }
  if (record.mouth_patch.empty()) record.found = false;
}

// One crop as one base64 string: short enough for cv::FileStorage (4096 characters per
// string), and a 13,000-face cache stays a few tens of megabytes.
std::string encode_patch(const cv::Mat& patch) {
  if (patch.empty()) return {};
  std::istringstream in(std::string(reinterpret_cast<const char*>(patch.data), patch.total()));
  std::ostringstream out;
  dlib::base64().encode(in, out);
  std::string text = out.str();
  text.erase(std::remove(text.begin(), text.end(), '\n'), text.end());
  return text;
}

cv::Mat decode_patch(const std::string& text) {
  if (text.empty()) return {};
  std::istringstream in(text);
  std::ostringstream out;
  dlib::base64().decode(in, out);
  const std::string bytes = out.str();
  if (bytes.size() != static_cast<std::size_t>(kMouthPatchWidth * kMouthPatchHeight)) return {};
  cv::Mat patch(kMouthPatchHeight, kMouthPatchWidth, CV_8U);
  std::copy(bytes.begin(), bytes.end(), patch.data);
  return patch;
}
}  // namespace

std::size_t LandmarkCache::found_count() const {
  std::size_t n = 0;
  for (const auto& r : records) n += r.found;
  return n;
}

std::string describe_detector(const LandmarkDetectorOptions& o) {
  const std::string model = resolve_landmark_model_path(o.model_path);
  std::error_code ec;
  const auto size = fs::file_size(model, ec);
  // "fit 2": the shape predictor's sub-pixel evaluation (654f4df); caches of the whole-pixel
  // one before it hold other landmarks and are extracted again.
  return fs::path(model).filename().string() + " size " + std::to_string(ec ? 0 : size) +
         " working_size " + std::to_string(o.working_size) + " upsample " + std::to_string(o.upsample) +
         " whole_image_face " + std::to_string(o.whole_image_face) + " fit 2";
}

LandmarkCache extract_landmarks(const std::string& root, const std::vector<std::string>& files,
                                const LandmarkDetector& detector, int jobs, const ProgressCallback& progress) {
  LandmarkCache cache;
  cache.detector = describe_detector(detector.options());
  cache.files = files;
  cache.records.resize(files.size());
  const int threads = resolve_jobs(jobs);
  std::vector<LandmarkDetector> clones(static_cast<std::size_t>(threads), detector);
  // parallel_for hands out items in order; each worker needs its own detector, so items
  // are split into `threads` interleaved strands, one per clone.
  std::mutex progress_mutex;
  std::size_t total_done = 0;
  parallel_for(static_cast<std::size_t>(threads), threads, [&](std::size_t strand) {
    for (std::size_t i = strand; i < files.size(); i += static_cast<std::size_t>(threads)) {
      cache.records[i] = detect_centre_face(clones[strand], (fs::path(root) / files[i]).string());
      if (progress) {
        std::lock_guard<std::mutex> lock(progress_mutex);
        progress(++total_done, files.size());
      }
    }
  });
  return cache;
}

void save_landmark_cache(const std::string& path, const LandmarkCache& cache) {
  cv::Mat data(static_cast<int>(cache.records.size()), kRecordWidth, CV_32F);
  for (int i = 0; i < data.rows; ++i) {
    const LandmarkRecord& r = cache.records[static_cast<std::size_t>(i)];
    float* row = data.ptr<float>(i);
    row[0] = r.found;
    row[1] = static_cast<float>(r.faces_detected);
    row[2] = static_cast<float>(r.box.x);
    row[3] = static_cast<float>(r.box.y);
    row[4] = static_cast<float>(r.box.width);
    row[5] = static_cast<float>(r.box.height);
    for (int p = 0; p < kLandmarkCount; ++p) {
      row[6 + 2 * p] = r.landmarks[static_cast<std::size_t>(p)].x;
      row[7 + 2 * p] = r.landmarks[static_cast<std::size_t>(p)].y;
    }
  }
  const fs::path parent = fs::path(path).parent_path();
  if (!parent.empty()) fs::create_directories(parent);
  save_model_file(path, kCacheFormat, kCacheVersion, [&](cv::FileStorage& fs) {
    fs << "detector" << cache.detector;
    fs << "files" << cache.files;
    fs << "records" << data;
    fs << "appearance_layout" << mouth_appearance_layout();
    fs << "patches" << "[";
    for (const LandmarkRecord& r : cache.records) fs << encode_patch(r.found ? r.mouth_patch : cv::Mat());
    fs << "]";
  });
}

LandmarkCache load_landmark_cache(const std::string& path) {
  LandmarkCache cache;
  load_model_file(path, kCacheFormat, kCacheVersion, [&](const ModelReader& root, int) {
    cache.detector = root.text("detector");
    const cv::FileNode files = root.child("files").node();
    if (!files.isSeq()) root.fail("files", "expected a sequence of file names");
    for (const auto& f : files) cache.files.push_back(static_cast<std::string>(f));
    cv::Mat data;
    cv::read(root.child("records").node(), data);
    if (data.type() != CV_32F || data.cols != kRecordWidth || data.rows != static_cast<int>(cache.files.size()))
      root.fail("records", "expected " + std::to_string(cache.files.size()) + " x " +
                               std::to_string(kRecordWidth) + " float values");
    cache.records.resize(cache.files.size());
    for (int i = 0; i < data.rows; ++i) {
      const float* row = data.ptr<float>(i);
      LandmarkRecord& r = cache.records[static_cast<std::size_t>(i)];
      r.found = row[0] != 0.0f;
      r.faces_detected = static_cast<int>(row[1]);
      r.box = cv::Rect(static_cast<int>(row[2]), static_cast<int>(row[3]), static_cast<int>(row[4]),
                       static_cast<int>(row[5]));
      for (int p = 0; p < kLandmarkCount; ++p) {
        r.landmarks[static_cast<std::size_t>(p)] = cv::Point2f(row[6 + 2 * p], row[7 + 2 * p]);
        if (r.found && !(std::isfinite(row[6 + 2 * p]) && std::isfinite(row[7 + 2 * p])))
          root.fail("records", "non-finite landmark in row " + std::to_string(i));
      }
    }
    // Crops missing, or made for another layout: left empty, to be made again.
    if (!root.has("patches") || !root.has("appearance_layout") || root.text("appearance_layout") != mouth_appearance_layout())
      return;
    const cv::FileNode patches = root.child("patches").node();
    if (!patches.isSeq() || static_cast<int>(patches.size()) != data.rows)
      root.fail("patches", "expected " + std::to_string(data.rows) + " mouth crops");
    int i = 0;
    for (const auto& p : patches) {
      const std::string text = static_cast<std::string>(p);
      LandmarkRecord& r = cache.records[static_cast<std::size_t>(i)];
      try {
        r.mouth_patch = decode_patch(text);
      } catch (const dlib::base64::decode_error&) {
        r.mouth_patch = cv::Mat();
      }
      if (!text.empty() && r.mouth_patch.empty())
        root.fail("patches", "crop " + std::to_string(i) + " is not a base64 48 x 32 grey image");
      ++i;
    }
  });
  return cache;
}

std::string default_landmark_cache_path(const std::string& root) {
  fs::path base;
  if (const char* xdg = std::getenv("XDG_CACHE_HOME"); xdg && *xdg)
    base = xdg;
  else if (const char* home = std::getenv("HOME"); home && *home)
    base = fs::path(home) / ".cache";
  else
    base = fs::temp_directory_path();
  std::error_code ec;
  const fs::path absolute = fs::weakly_canonical(root, ec);
  char hash[32];
  std::snprintf(hash, sizeof hash, "%016zx", std::hash<std::string>{}((ec ? fs::path(root) : absolute).string()));
  return (base / "emotune" / ("landmarks-" + std::string(hash) + ".yml")).string();
}

namespace {
LandmarkCache cached_landmarks_with(const std::string& root, const std::vector<std::string>& files,
                                    const std::string& cache_path, const std::string& key,
                                    const std::function<LandmarkDetector()>& detector, int jobs,
                                    const ProgressCallback& progress, const CacheNote& note) {
  std::unordered_map<std::string, const LandmarkRecord*> known;
  LandmarkCache previous;
  if (fs::exists(cache_path)) {
    try {
      previous = load_landmark_cache(cache_path);
    } catch (const FormatError&) {
      previous = {};  // a damaged cache is rebuilt
    } catch (const cv::Exception&) {
      previous = {};  // a record block OpenCV cannot parse: rebuilt too
    }
    if (previous.detector == key)
      for (std::size_t i = 0; i < previous.files.size(); ++i) known[previous.files[i]] = &previous.records[i];
  }
  std::vector<std::string> missing;
  for (const auto& f : files)
    if (!known.count(f)) missing.push_back(f);
  LandmarkCache extracted;
  if (!missing.empty()) extracted = extract_landmarks(root, missing, detector(), jobs, progress);
  for (std::size_t i = 0; i < missing.size(); ++i) known[missing[i]] = &extracted.records[i];

  LandmarkCache result;
  result.detector = key;
  result.files = files;
  for (const auto& f : files) result.records.push_back(*known.at(f));
  std::vector<std::size_t> uncropped;
  for (std::size_t i = 0; i < files.size(); ++i)
    if (result.records[i].found && result.records[i].mouth_patch.empty()) uncropped.push_back(i);
  if (!uncropped.empty()) {
    if (note)
      note(cache_path + " has no mouth crops for " + std::to_string(uncropped.size()) +
           " faces (an older cache): reading those images again to add them (no detection)");
    parallel_for(uncropped.size(), jobs, [&](std::size_t k) {
      const std::size_t i = uncropped[k];
      add_mouth_patch(result.records[i], (fs::path(root) / files[i]).string());
    }, progress);
  }
  if (!missing.empty() || !uncropped.empty()) {
    // Keep what the old cache knew about other files, so subsets never shrink it.
    LandmarkCache merged = result;
    const std::unordered_set<std::string> wanted(files.begin(), files.end());
    if (previous.detector == key)
      for (std::size_t i = 0; i < previous.files.size(); ++i)
        if (!wanted.count(previous.files[i])) {
          merged.files.push_back(previous.files[i]);
          merged.records.push_back(previous.records[i]);
        }
    save_landmark_cache(cache_path, merged);
  }
  return result;
}

}  // namespace

LandmarkCache cached_landmarks(const std::string& root, const std::vector<std::string>& files,
                               const std::string& cache_path, const LandmarkDetectorOptions& detector, int jobs,
                               const ProgressCallback& progress, const CacheNote& note) {
  return cached_landmarks_with(root, files, cache_path, describe_detector(detector),
                               [&] { return LandmarkDetector(detector); }, jobs, progress, note);
}

LandmarkCache cached_landmarks(const std::string& root, const std::vector<std::string>& files,
                               const std::string& cache_path, const LandmarkDetector& detector, int jobs,
                               const ProgressCallback& progress, const CacheNote& note) {
  return cached_landmarks_with(root, files, cache_path, describe_detector(detector.options()),
                               [&] { return detector; }, jobs, progress, note);
}

}  // namespace emotune
