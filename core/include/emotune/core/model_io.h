#pragma once
// One readable model format for every emotune model: cv::FileStorage (YAML, or JSON
// for a .json name, XML for .xml). Each file starts with `format: <name>` and `version: <int>` and
// ends with `end_of_model: 1`, so a file cut short anywhere is refused. Doubles are
// written with 17 significant digits: save/load round trips are exact (except that
// -0.0 reads back as 0.0). Every reader checks every field and throws ModelFormatError
// naming the file and the field; write_vector and write_matrix (so every vector and
// matrix of a model) refuse non-finite values with InvalidArgument. Scalars such as
// LinearRanker::score_mean are written as they are; a non-finite one is refused when read.
//
// Thread safety: free functions on their arguments; calls on different files or
// FileStorage objects may run at once. A ModelReader is used by one thread at a time.
#include <cstdint>
#include <functional>
#include <string>

#include <opencv2/core/persistence.hpp>

#include "emotune/core/pca.h"
#include "emotune/core/rank_svm.h"
#include "emotune/core/strength_regressor.h"
#include "emotune/core/types.h"

namespace emotune {

// A model file's FormatError: place() is the dotted field path; what() is
// "<file>: <field>: <problem>" (or "<file>: <problem>" for the whole file).
class ModelFormatError : public FormatError {
 public:
  using FormatError::FormatError;
  const std::string& field() const { return place(); }
};

// Reading context: the file name and the dotted path of the node being read, so every
// error can say "model.yml: clusters[3].ranker.weights: expected 98 values, found 97".
// Valid only while the cv::FileStorage holding `node` lives. Every accessor below throws
// ModelFormatError naming the file and the field's path when the node is not what it asks.
class ModelReader {
 public:
  ModelReader(const cv::FileNode& node, std::string file, std::string path);
  ModelReader child(const std::string& key) const;      // requires a map holding `key`
  ModelReader element(int index) const;                 // requires a sequence, 0 <= index < size()
  bool has(const std::string& key) const;               // a map holding `key`; never throws
  int size() const;                                     // sequence length; requires a sequence
  double real(const std::string& key) const;            // finite number (an integer is one too)
  int integer(const std::string& key) const;
  std::string text(const std::string& key) const;
  // A sequence of finite numbers; with expected_size >= 0 exactly that many.
  Vector vector(const std::string& key, int expected_size = -1) const;
  // A {rows, cols, data} map (data row-major); a negative expected size accepts any.
  Matrix matrix(const std::string& key, int expected_rows = -1, int expected_cols = -1) const;
  // Always throws ModelFormatError(file(), <path>.field, problem).
  [[noreturn]] void fail(const std::string& field, const std::string& problem) const;
  const std::string& file() const { return file_; }
  const cv::FileNode& node() const { return node_; }

 private:
  cv::FileNode node_;
  std::string file_, path_;
};

// Writes Eigen data as plain numeric sequences (vectors) or {rows, cols, data} maps.
// throws: InvalidArgument naming `key` when a value is not finite.
void write_vector(cv::FileStorage& fs, const std::string& key, const Vector& v);
void write_matrix(cv::FileStorage& fs, const std::string& key, const Matrix& m);

// Value types <-> nodes. write_* emit a map under `key` (InvalidArgument as write_vector);
// read_* read the map `r` is at and check its consistency (dimensions >= 1 and matching
// `expected_*` when >= 0, positive standard deviations, orthonormal PCA components,
// non-negative variances, s_min <= s_max), throwing ModelFormatError otherwise.
void write_ranker(cv::FileStorage& fs, const std::string& key, const LinearRanker& r);
LinearRanker read_ranker(const ModelReader& r, int expected_dimension = -1);
void write_pca(cv::FileStorage& fs, const std::string& key, const Pca& p);
Pca read_pca(const ModelReader& r);
void write_regressor(cv::FileStorage& fs, const std::string& key, const StrengthRegressor& g);
StrengthRegressor read_regressor(const ModelReader& r, int expected_output_dimension = -1);

// Writes `path` atomically (temporary name, then rename) with the format header, calling
// body(fs) for the content; an existing file is replaced (whether it may be is the
// caller's check). The text is built in memory first, so a throwing body leaves no file.
// throws: FileError naming the file on I/O failure; what body throws.
void save_model_file(const std::string& path, const std::string& format, int version,
                     const std::function<void(cv::FileStorage&)>& body);

// The largest model file read (bytes), checked before it is read into memory: far above
// any model Emotune writes or ships.
inline constexpr std::int64_t kMaxModelFileBytes = std::int64_t{256} << 20;

// Reads `path` and parses it as parse_model_text does. Also a ModelFormatError: a
// missing, empty or not regular file (never opens a pipe or device), one that cannot be
// opened or read, or one larger than kMaxModelFileBytes.
int load_model_file(const std::string& path, const std::string& format, int max_version,
                    const std::function<void(const ModelReader& root, int version)>& body);

// Parses the text of a model file (YAML; JSON or XML when `name` ends in .json or .xml),
// checks `format`, 1 <= version <= max_version and the end marker, and calls
// body(root, version). `name` names the file in errors. Returns the file's version.
// Throws ModelFormatError for an empty, truncated or unparsable text, a wrong format or
// version, an integer beyond 32 bits anywhere (OpenCV would wrap it), nesting deeper than
// 512 levels (OpenCV's parser would overflow the stack), and what body throws.
int parse_model_text(const std::string& text, const std::string& name, const std::string& format, int max_version,
                     const std::function<void(const ModelReader& root, int version)>& body);
// The leading top-level scalar fields of `path` alone (format, version and whatever
// scalars follow them up to the first map or sequence: a model's names), read without
// parsing the rest: for listing many large model files. Checks `format` and the version as
// load_model_file does, not the end marker (load_model_file checks it when the model is
// read). Throws ModelFormatError as load_model_file.
int load_model_header(const std::string& path, const std::string& format, int max_version,
                      const std::function<void(const ModelReader& header, int version)>& body);

// Single-model convenience files: formats emotune.ranker, emotune.pca and
// emotune.strength_regressor, version 1, the model under the key ranker / pca / regressor.
// save_* throw as save_model_file and write_*; load_* throw as load_model_file and read_*.
void save_ranker(const std::string& path, const LinearRanker& r);
LinearRanker load_ranker(const std::string& path);
void save_regressor(const std::string& path, const StrengthRegressor& g);
StrengthRegressor load_regressor(const std::string& path);
void save_pca(const std::string& path, const Pca& p);
Pca load_pca(const std::string& path);

}  // namespace emotune
