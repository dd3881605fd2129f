#pragma once
// Training data: motion files whose names carry the action and the style.
//   Bandai-Namco:  dataset-<n>_<action>_<style>_<NNN>.bvh   (style normal, happy, ...)
//   BML:           <actor>_<action>_<an|ha|nu|sa>_<rep>_fin.ptd (mapped to angry, happy,
//                  normal, sad)
//
// Thread safety: Take and the other structs are values; the functions read their
// arguments (and files) only and may run on many threads at once.
#include <cstdint>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include "emotune/core/parallel.h"
#include "emotune/motion/emotion_scale.h"
#include "emotune/motion/motion.h"

namespace emotune::motion {

struct TakeName {
  std::string action, style;
};
// std::nullopt when the file name follows neither pattern.
std::optional<TakeName> parse_take_name(const std::string& path);

struct Take {
  std::string path;
  std::string action, style;
  Motion motion;                  // normalized: metres, Y up, first frame at the origin
  double source_metres_per_unit = 0.01;  // the file's length unit
  Vector rotation_statistics;     // mean and std of every BVH rotation channel (empty for PTD)
  MotionReadReport reading;       // unit, up axis, reference pose, reader warnings
};

struct LoadFailure {
  std::string path, message;
};

struct TakeLoadOptions {
  MotionReadOptions read;                       // units, up axis, reference pose
  const std::map<std::string, TakeName>* labels = nullptr;  // file name -> label (take_labels.h)
};

// Every .bvh / .ptd file directly in each directory, sorted by name, read on `jobs`
// threads. Labels come from options.labels when it names the file, else from the file
// name. Unreadable files and files without a label go to `failures` (the rest still
// load). Takes whose skeleton differs from the first take's (names, parents, channel
// layout) are failures too: one training set has one skeleton. Takes whose positions or
// speeds are not finite numbers (values such as 1e300 overflow) are failures, and so is a
// named directory that is not a directory. A directory that cannot be listed throws
// std::filesystem::filesystem_error; nothing else throws for one file.
std::vector<Take> load_takes(const std::vector<std::string>& directories, int jobs,
                             std::vector<LoadFailure>* failures,
                             const emotune::ProgressCallback& progress = {},
                             const TakeLoadOptions& options = {});

// One take from a motion already read (normalizes it); used by load_takes and tests.
// Throws std::runtime_error for fewer than 2 frames or positions or speeds that are not
// finite.
Take make_take(const std::string& path, const TakeName& name, const Motion& raw,
               const Vector& rotation_statistics);

// Mean and standard deviation over frames of every rotation channel of a BVH file
// (2 values per rotation channel, in channel order).
Vector rotation_channel_statistics(const Skeleton& skeleton, const Matrix& channels);


// Take indices of one train/test split.
struct TakeSplit {
  std::vector<int> train, test;
};

// Stratified half split of the takes on `scale`: every (action, style) group with at
// least 2 takes is shuffled with `seed` and halved (the extra take of an odd group
// trains); single-take groups train. Takes off the scale are in neither part.
TakeSplit split_half(const std::vector<Take>& takes, const EmotionScale& scale, std::uint64_t seed);

}  // namespace emotune::motion
