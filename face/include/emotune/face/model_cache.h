#pragma once
// The per-user cache of models decoded once into a form that loads in milliseconds
// ($XDG_CACHE_HOME/emotune, else ~/.cache/emotune). A cache is never required: every
// function here reports failure by its result, never by an exception, and the callers then
// load the original model as if there were no cache.
//
// Thread safety: the free functions may be called from many threads (and processes) at
// once; a reader sees the old file or the new one.
#include <cstddef>
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

namespace emotune {

// $XDG_CACHE_HOME/emotune, else $HOME/.cache/emotune; empty when neither variable is set.
// Does not create the folder.
std::string model_cache_directory();

// The folder a cache option means: `option` when not empty, else model_cache_directory().
std::string resolve_model_cache_directory(const std::string& option);

// A whole file mapped read-only into memory (pages are read when first touched, and shared
// with every other process mapping the same file).
// Thread safety: immutable after open(); safe to read from many threads.
class MappedFile {
 public:
  // The file mapped, or null when it is missing, empty, or cannot be mapped.
  static std::shared_ptr<const MappedFile> open(const std::string& path);
  ~MappedFile();
  MappedFile(const MappedFile&) = delete;
  MappedFile& operator=(const MappedFile&) = delete;

  const unsigned char* data() const { return data_; }
  std::size_t size() const { return size_; }

 private:
  MappedFile(const unsigned char* data, std::size_t size) : data_(data), size_(size) {}
  const unsigned char* data_;
  std::size_t size_;
};

// Writes `bytes` to `path` through a temporary file beside it and a rename, creating the
// folder first: a reader sees the old file or the new one, never half of one. Returns false,
// leaving nothing behind, when anything fails (a folder that cannot be made or written, a
// full disk).
bool write_cache_file(const std::string& path, const std::vector<unsigned char>& bytes);

// The size and modification time (nanoseconds) of a file, the key a cache made from it
// keeps; false when the file cannot be read.
struct FileStamp {
  std::uint64_t size = 0;
  std::int64_t mtime_ns = 0;
};
bool file_stamp(const std::string& path, FileStamp* stamp);

// CRC-32 (zlib's) of `size` bytes, continuing from `crc` (0 to start). Pure.
std::uint32_t cache_checksum(const void* data, std::size_t size, std::uint32_t crc = 0);

}  // namespace emotune
