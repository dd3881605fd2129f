#pragma once
// Landmarks of a whole image collection, extracted once (in parallel) and kept in a cache
// file with each face's aligned mouth crop, so that training and evaluation rerun without
// decoding an image (docs/BENCHMARKS.md "Face model").
//
// Thread safety: the records are plain values; the functions may run on many threads at
// once for different cache files (one file is not locked against a concurrent writer, but
// it is replaced atomically).
#include <functional>
#include <string>
#include <vector>

#include "emotune/core/parallel.h"
#include "emotune/face/landmark_detector.h"

namespace emotune {

struct LandmarkRecord {
  bool found = false;       // a face was detected (misses carry no landmarks)
  int faces_detected = 0;   // how many faces the detector saw
  cv::Rect box;             // the face used: the one nearest the image centre
  Landmarks landmarks{};
  cv::Mat mouth_patch;      // mouth_patch() of the face (48 x 32 grey); empty for misses
};

struct LandmarkCache {
  std::string detector;                // describes model + options; a cache is reused only if it matches
  std::vector<std::string> files;      // relative paths
  std::vector<LandmarkRecord> records;  // same order as files
  std::size_t found_count() const;
};

// What a detector with these options means for a cache key (model file name and size,
// options, and the version of the landmark fit). Needs no loaded model.
std::string describe_detector(const LandmarkDetectorOptions& options);

// Detects the face nearest the image centre in each <root>/<file> on `jobs` threads (one
// detector clone per thread) and crops its mouth. Unreadable images count as misses, and
// so does a face whose mouth cannot be cropped (mouth_patch throws). ensures: one record
// per file, in the order of `files`; `detector` itself is not used (clones are).
LandmarkCache extract_landmarks(const std::string& root, const std::vector<std::string>& files,
                                const LandmarkDetector& detector, int jobs,
                                const ProgressCallback& progress = {});

// cv::FileStorage file (landmarks as numbers, each mouth crop as one base64 string),
// written atomically, its folder created first. Throws FileError (save_model_file) or
// std::filesystem::filesystem_error (the folder) on failure.
void save_landmark_cache(const std::string& path, const LandmarkCache& cache);
// Throws ModelFormatError naming the file on a bad cache. A cache from before mouth crops
// (no `patches`) or one whose crops have another mouth_appearance_layout() loads with
// empty mouth_patch fields.
LandmarkCache load_landmark_cache(const std::string& path);

// $XDG_CACHE_HOME/emotune (else ~/.cache/emotune, else the temp dir) /
// landmarks-<hash of root>.yml: outside the source tree.
std::string default_landmark_cache_path(const std::string& root);

// A one-line note on a long step a cache update is about to take (for the user).
using CacheNote = std::function<void(const std::string&)>;

// Loads `cache_path` and reuses every record whose file and detector match, extracts the
// rest (loading the landmark model only then), crops the mouths of reused faces that have
// no crop yet (an older cache: the images are read again, no detection; `note` says so
// first), and rewrites the cache if anything was added (records of other files it held are
// kept). A bad cache file is replaced. ensures: one record per file, in the order of
// `files`. Throws LandmarkModelError as LandmarkDetector, FileError when the cache cannot
// be written (as save_landmark_cache).
LandmarkCache cached_landmarks(const std::string& root, const std::vector<std::string>& files,
                               const std::string& cache_path, const LandmarkDetectorOptions& detector,
                               int jobs, const ProgressCallback& progress = {}, const CacheNote& note = {});
// The same with an already loaded detector.
LandmarkCache cached_landmarks(const std::string& root, const std::vector<std::string>& files,
                               const std::string& cache_path, const LandmarkDetector& detector,
                               int jobs, const ProgressCallback& progress = {}, const CacheNote& note = {});

}  // namespace emotune
