#pragma once
// dlib's 68-point shape predictor in a flat layout, read from dlib's .dat file or from the
// compact cache made once from it (internal to emotune_face; LandmarkDetector uses it).
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include <dlib/image_processing.h>
#include <dlib/opencv/cv_image.h>

#include "emotune/face/landmark_detector.h"

namespace emotune::detail {

// dlib's shape_predictor evaluated here (hand-written because dlib's loop waits on each of
// its 7,500 scattered leaf reads (this one's cost per face: docs/BENCHMARKS.md "Face
// editing") and rounds the landmarks to whole pixels): the same cascade, the trees walked first and their leaves summed with
// the next ones prefetched, sub-pixel results. Each level's splits and leaves are two flat
// arrays inside one block of memory (the cache file's layout, mapped as it is when read
// from the cache), which cuts the cache and TLB misses against dlib's one allocation per
// leaf; the arithmetic and its order are dlib's, so the landmarks are the same to the bit.
// Thread safety: immutable; operator() is safe from many threads at once.
struct ShapePredictor {
  struct Split {
    std::uint32_t idx1, idx2;  // feature pixels compared
    float thresh;
  };
  struct Level {
    std::vector<unsigned long> anchor_idx;
    std::vector<dlib::vector<float, 2>> deltas;
    std::size_t trees = 0, splits_per_tree = 0;  // full trees: splits_per_tree + 1 leaves each
    const Split* splits = nullptr;               // tree t's at t * splits_per_tree
    const float* leaves = nullptr;               // tree t's leaf l at (t * (splits_per_tree + 1) + l) * values
  };
  dlib::matrix<float, 0, 1> initial_shape;
  std::vector<Level> levels;
  std::shared_ptr<const void> storage;  // the memory `splits` and `leaves` point into

  std::size_t num_parts() const { return static_cast<std::size_t>(initial_shape.size() / 2); }
  Landmarks operator()(const dlib::cv_image<unsigned char>& image, const dlib::rectangle& rect) const;
};

struct LoadedPredictor {
  std::shared_ptr<const ShapePredictor> predictor;
  LandmarkModelSource source = LandmarkModelSource::kModelFileOnly;
};

// The cache file for the .dat at `model_path` in `cache_directory`: one per model path.
std::string predictor_cache_path(const std::string& model_path, const std::string& cache_directory);

// The predictor of the dlib .dat at `model_path`: from its cache in `cache_directory` when
// that is valid for the .dat's current path, size and mtime; else from the .dat, writing
// the cache for the next time (silently skipped when that fails; an empty
// `cache_directory` means no cache). Throws LandmarkModelError naming the path when the
// .dat is missing or not a dlib 68-point shape predictor.
LoadedPredictor load_shape_predictor(const std::string& model_path, const std::string& cache_directory);

}  // namespace emotune::detail
