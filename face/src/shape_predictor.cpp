#include "shape_predictor.h"

#include <algorithm>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <limits>
#include <stdexcept>

#include "emotune/core/safe_file.h"
#include "emotune/face/model_cache.h"

namespace emotune::detail {
namespace fs = std::filesystem;

Landmarks ShapePredictor::operator()(const dlib::cv_image<unsigned char>& image, const dlib::rectangle& rect) const {
  dlib::matrix<float, 0, 1> shape = initial_shape;
  std::vector<float> pixels;
  std::vector<const float*> leaves;
  const std::size_t values = static_cast<std::size_t>(shape.size());
  for (const Level& level : levels) {
    dlib::impl::extract_feature_pixel_values(image, rect, shape, initial_shape, level.anchor_idx, level.deltas, pixels);
    const std::size_t depth = level.splits_per_tree;
    leaves.resize(level.trees);
    for (std::size_t t = 0; t < level.trees; ++t) {
      if (t + 4 < level.trees) {
        const char* ahead = reinterpret_cast<const char*>(&level.splits[(t + 4) * depth]);
        for (std::size_t b = 0; b < depth * sizeof(Split); b += 64) __builtin_prefetch(ahead + b);
      }
      const Split* splits = &level.splits[t * depth];
      std::size_t node = 0;
      while (node < depth)
        node = pixels[splits[node].idx1] - pixels[splits[node].idx2] > splits[node].thresh ? 2 * node + 1
                                                                                            : 2 * node + 2;
      leaves[t] = &level.leaves[(t * (depth + 1) + node - depth) * values];
      for (std::size_t k = 0; k < values; k += 16) __builtin_prefetch(leaves[t] + k);
    }
    float* out = &shape(0);
    for (const float* leaf : leaves)
      for (std::size_t k = 0; k < values; ++k) out[k] += leaf[k];
  }
  const dlib::point_transform_affine to_image = dlib::impl::unnormalizing_tform(rect);
  Landmarks landmarks;
  for (int i = 0; i < kLandmarkCount; ++i) {
    const dlib::vector<double, 2> p = to_image(dlib::impl::location(shape, static_cast<unsigned long>(i)));
    landmarks[i] = cv::Point2f(static_cast<float>(p.x()), static_cast<float>(p.y()));
  }
  return landmarks;
}

namespace {

const char* const kHowToGet =
    "install the Debian package libdlib-data (apt-get install libdlib-data), or point "
    "--landmarks / $EMOTUNE_LANDMARKS at dlib's shape_predictor_68_face_landmarks.dat";

// The cache file (native byte order, every array 8-byte aligned): Header, the .dat's path,
// one LevelHeader per cascade level, the initial shape, per level its anchors, deltas and
// splits, then every level's leaves (96 % of the file, last).
constexpr char kMagic[8] = {'E', 'M', 'O', 'T', 'S', 'P', '6', '8'};
constexpr std::uint32_t kFormatVersion = 1;
constexpr std::uint32_t kByteOrder = 0x01020304;
// The checksum reads all but the leaves, and of the leaves the first 64 bytes of every
// 64 KiB: hashing all 65 MB of them costs more than the rest of the load (about 45 ms), a
// wrong leaf cannot make the evaluation read out of bounds (the splits and anchors, which
// index memory, are all hashed and range-checked), and the file is written atomically.
constexpr std::size_t kLeafSampleStride = 64 * 1024, kLeafSampleBytes = 64;

struct Header {
  char magic[8];
  std::uint32_t version, byte_order;
  std::uint64_t total_bytes;
  std::uint64_t source_size;
  std::int64_t source_mtime_ns;
  std::uint32_t path_bytes;
  std::uint32_t values;  // 2 x the number of landmarks
  std::uint32_t levels;
  std::uint32_t checksum;
};
static_assert(sizeof(Header) == 56, "the header is written as it is in memory");

struct LevelHeader {
  std::uint32_t features, trees, splits_per_tree, reserved;
};

std::size_t padded(std::size_t n) { return (n + 7) & ~std::size_t{7}; }

std::uint32_t file_checksum(const unsigned char* data, std::size_t leaves_offset, std::size_t total) {
  Header header;
  std::memcpy(&header, data, sizeof header);
  header.checksum = 0;
  std::uint32_t crc = cache_checksum(&header, sizeof header);
  crc = cache_checksum(data + sizeof header, leaves_offset - sizeof header, crc);
  for (std::size_t at = leaves_offset; at < total; at += kLeafSampleStride)
    crc = cache_checksum(data + at, std::min(kLeafSampleBytes, total - at), crc);
  return crc;
}

// Appends arrays to a growing file image, each padded to 8 bytes.
struct Writer {
  std::vector<unsigned char> bytes;
  template <class T>
  void put(const T* items, std::size_t count) {
    const std::size_t at = bytes.size();
    bytes.resize(at + padded(count * sizeof(T)), 0);
    if (count) std::memcpy(bytes.data() + at, items, count * sizeof(T));
  }
};

// Reads the arrays back, refusing any that would reach past the end.
struct Reader {
  const unsigned char* data;
  std::size_t size, at = 0;
  template <class T>
  const T* take(std::size_t count) {
    if (count > (size - at) / sizeof(T)) throw std::runtime_error("truncated");
    const T* items = reinterpret_cast<const T*>(data + at);
    at += std::min(size - at, padded(count * sizeof(T)));
    return items;
  }
};

struct CacheKey {
  std::string path;
  FileStamp stamp;
};

// The file image of the dlib .dat at `path` (dlib's deserialize(shape_predictor&) layout,
// read level by level so that at most one level is held twice). Throws what dlib throws,
// or dlib::serialization_error for trees that are not full and of one size, or indices
// that do not fit.
std::vector<unsigned char> pack_dat(const std::string& path, const CacheKey& key) {
  int version = 0;
  dlib::matrix<float, 0, 1> initial_shape;
  std::vector<std::vector<dlib::impl::regression_tree>> forests;
  std::vector<std::vector<unsigned long>> anchor_idx;
  std::vector<std::vector<dlib::vector<float, 2>>> deltas;
  dlib::deserialize(path) >> version >> initial_shape >> forests >> anchor_idx >> deltas;
  if (version != 1) throw dlib::serialization_error("unexpected shape_predictor version " + std::to_string(version));
  if (forests.size() != anchor_idx.size() || forests.size() != deltas.size())
    throw dlib::serialization_error("inconsistent cascade levels");
  const std::size_t values = static_cast<std::size_t>(initial_shape.size());

  Writer w;
  Header header{};
  std::memcpy(header.magic, kMagic, sizeof kMagic);
  header.version = kFormatVersion;
  header.byte_order = kByteOrder;
  header.source_size = key.stamp.size;
  header.source_mtime_ns = key.stamp.mtime_ns;
  header.path_bytes = static_cast<std::uint32_t>(key.path.size());
  header.values = static_cast<std::uint32_t>(values);
  header.levels = static_cast<std::uint32_t>(forests.size());
  w.put(&header, 1);
  w.put(key.path.data(), key.path.size());
  for (std::size_t i = 0; i < forests.size(); ++i) {
    const std::size_t splits = forests[i].empty() ? 0 : forests[i][0].splits.size();
    if (anchor_idx[i].size() != deltas[i].size() || anchor_idx[i].size() > UINT32_MAX ||
        forests[i].size() > UINT32_MAX || splits > UINT32_MAX)
      throw dlib::serialization_error("inconsistent feature pixels");
    const LevelHeader level{static_cast<std::uint32_t>(anchor_idx[i].size()),
                            static_cast<std::uint32_t>(forests[i].size()), static_cast<std::uint32_t>(splits), 0};
    w.put(&level, 1);
  }
  w.put(values ? &initial_shape(0) : nullptr, values);
  for (std::size_t i = 0; i < forests.size(); ++i) {
    std::vector<std::uint32_t> anchors;
    for (unsigned long a : anchor_idx[i]) anchors.push_back(static_cast<std::uint32_t>(std::min<unsigned long>(a, UINT32_MAX)));
    w.put(anchors.data(), anchors.size());
    std::vector<float> xy;
    for (const auto& d : deltas[i]) xy.insert(xy.end(), {d.x(), d.y()});
    w.put(xy.data(), xy.size());
    const std::size_t per_tree = forests[i].empty() ? 0 : forests[i][0].splits.size();
    std::vector<ShapePredictor::Split> splits;
    for (const dlib::impl::regression_tree& tree : forests[i]) {
      if (tree.splits.size() != per_tree || tree.leaf_values.size() != per_tree + 1)
        throw dlib::serialization_error("regression trees of different sizes");
      for (const dlib::impl::split_feature& s : tree.splits) {
        if (s.idx1 > UINT32_MAX || s.idx2 > UINT32_MAX) throw dlib::serialization_error("split feature index too large");
        splits.push_back({static_cast<std::uint32_t>(s.idx1), static_cast<std::uint32_t>(s.idx2), s.thresh});
      }
    }
    w.put(splits.data(), splits.size());
  }
  const std::size_t leaves_offset = w.bytes.size();
  for (std::size_t i = 0; i < forests.size(); ++i) {
    for (const dlib::impl::regression_tree& tree : forests[i])
      for (const dlib::matrix<float, 0, 1>& leaf : tree.leaf_values) {
        if (static_cast<std::size_t>(leaf.size()) != values) throw dlib::serialization_error("leaf of the wrong size");
        w.put(values ? &leaf(0) : nullptr, values);  // values is even: no padding between leaves
      }
    std::vector<dlib::impl::regression_tree>().swap(forests[i]);
  }
  Header* written = reinterpret_cast<Header*>(w.bytes.data());
  written->total_bytes = w.bytes.size();
  written->checksum = file_checksum(w.bytes.data(), leaves_offset, w.bytes.size());
  return std::move(w.bytes);
}

// The predictor over a file image (the cache file's layout) in `storage`, after checking
// its structure; `key` receives the .dat it was made from. Throws std::runtime_error
// saying what is wrong.
std::shared_ptr<const ShapePredictor> view(const unsigned char* data, std::size_t size,
                                           std::shared_ptr<const void> storage, CacheKey* key) {
  Reader r{data, size};
  const Header& h = *r.take<Header>(1);
  if (std::memcmp(h.magic, kMagic, sizeof kMagic) != 0) throw std::runtime_error("not a landmark model cache");
  if (h.version != kFormatVersion || h.byte_order != kByteOrder) throw std::runtime_error("another format version");
  if (h.total_bytes != size) throw std::runtime_error("truncated or padded");
  if (h.values == 0 || h.values % 2 != 0 || h.levels == 0 || h.levels > 1000) throw std::runtime_error("bad sizes");
  const char* path = r.take<char>(h.path_bytes);
  key->path.assign(path, h.path_bytes);
  key->stamp = {h.source_size, h.source_mtime_ns};
  const LevelHeader* level_headers = r.take<LevelHeader>(h.levels);
  auto predictor = std::make_shared<ShapePredictor>();
  const float* initial = r.take<float>(h.values);
  predictor->initial_shape.set_size(h.values);
  std::copy(initial, initial + h.values, &predictor->initial_shape(0));
  const std::size_t parts = h.values / 2;
  for (std::uint32_t i = 0; i < h.levels; ++i) {
    const LevelHeader& lh = level_headers[i];
    ShapePredictor::Level level;
    const std::uint32_t* anchors = r.take<std::uint32_t>(lh.features);
    const float* xy = r.take<float>(2 * std::size_t{lh.features});
    for (std::uint32_t f = 0; f < lh.features; ++f) {
      if (anchors[f] >= parts) throw std::runtime_error("anchor out of range");
      level.anchor_idx.push_back(anchors[f]);
      level.deltas.emplace_back(xy[2 * f], xy[2 * f + 1]);
    }
    level.trees = lh.trees;
    level.splits_per_tree = lh.splits_per_tree;
    level.splits = r.take<ShapePredictor::Split>(std::size_t{lh.trees} * lh.splits_per_tree);
    for (std::size_t s = 0; s < level.trees * level.splits_per_tree; ++s)
      if (level.splits[s].idx1 >= lh.features || level.splits[s].idx2 >= lh.features)
        throw std::runtime_error("split feature out of range");
    predictor->levels.push_back(std::move(level));
  }
  const std::size_t leaves_offset = r.at;
  for (ShapePredictor::Level& level : predictor->levels)
    level.leaves = r.take<float>(level.trees * (level.splits_per_tree + 1) * h.values);
  if (r.at != size) throw std::runtime_error("trailing bytes");
  if (file_checksum(data, leaves_offset, size) != h.checksum) throw std::runtime_error("checksum mismatch");
  predictor->storage = std::move(storage);
  return predictor;
}

bool same_key(const CacheKey& a, const CacheKey& b) {
  return a.path == b.path && a.stamp.size == b.stamp.size && a.stamp.mtime_ns == b.stamp.mtime_ns;
}

std::string absolute_path(const std::string& path) {
  std::error_code ec;
  const fs::path canonical = fs::weakly_canonical(fs::absolute(path, ec), ec);
  return ec ? path : canonical.string();
}

}  // namespace

std::string predictor_cache_path(const std::string& model_path, const std::string& cache_directory) {
  const std::string absolute = absolute_path(model_path);
  char name[48];
  std::snprintf(name, sizeof name, "shape_predictor-%08x.bin", cache_checksum(absolute.data(), absolute.size()));
  return (fs::path(cache_directory) / name).string();
}

LoadedPredictor load_shape_predictor(const std::string& model_path, const std::string& cache_directory) {
  const std::string problem = input_file_problem(model_path);  // a folder or pipe is named, never opened
  if (problem == "no such file") throw LandmarkModelError("landmark model '" + model_path + "' not found: " + kHowToGet);
  if (!problem.empty()) throw LandmarkModelError("landmark model '" + model_path + "' " + problem);
  CacheKey key{absolute_path(model_path), {}};
  if (!file_stamp(model_path, &key.stamp))
    throw LandmarkModelError("landmark model '" + model_path + "' not found: " + kHowToGet);
  const std::string cache = cache_directory.empty() ? std::string() : predictor_cache_path(model_path, cache_directory);
  if (!cache.empty()) {
    if (std::shared_ptr<const MappedFile> mapped = MappedFile::open(cache)) {
      try {
        CacheKey made_from;
        auto predictor = view(mapped->data(), mapped->size(), mapped, &made_from);
        if (same_key(made_from, key) && predictor->num_parts() == static_cast<std::size_t>(kLandmarkCount))
          return {std::move(predictor), LandmarkModelSource::kCache};
      } catch (const std::exception&) {
        // stale or corrupt: made again below
      }
    }
  }
  auto image = std::make_shared<std::vector<unsigned char>>();
  std::shared_ptr<const ShapePredictor> predictor;
  try {
    *image = pack_dat(model_path, key);
    CacheKey made_from;
    predictor = view(image->data(), image->size(), image, &made_from);
  } catch (const std::exception& e) {
    throw LandmarkModelError("landmark model '" + model_path + "' is not a readable dlib shape predictor (" +
                             e.what() + "): " + kHowToGet);
  }
  if (predictor->num_parts() != static_cast<std::size_t>(kLandmarkCount))
    throw LandmarkModelError("landmark model '" + model_path + "' predicts " + std::to_string(predictor->num_parts()) +
                             " points, not 68: " + kHowToGet);
  const bool cached = !cache.empty() && write_cache_file(cache, *image);
  return {std::move(predictor), cached ? LandmarkModelSource::kModelFileCached : LandmarkModelSource::kModelFileOnly};
}

}  // namespace emotune::detail
