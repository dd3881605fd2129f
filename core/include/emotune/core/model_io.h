#pragma once
// One readable model format for every emotune model: cv::FileStorage (YAML, or JSON
// for a .json name). Each file starts with `format: <name>` and `version: <int>` and
// ends with `end_of_model: 1`, so a file cut short anywhere is refused. Doubles are
// written with 17 significant digits: save/load round trips are exact (except that
// -0.0 reads back as 0.0). Every reader checks every field and throws ModelFormatError
// naming the file and the field; writers refuse non-finite values (InvalidArgument).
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
class ModelReader {
 public:
  ModelReader(const cv::FileNode& node, std::string file, std::string path);
  ModelReader child(const std::string& key) const;      // throws if missing
  ModelReader element(int index) const;                 // sequence element, throws if out of range
  bool has(const std::string& key) const;
  int size() const;                                     // sequence length
  double real(const std::string& key) const;            // finite number required
  int integer(const std::string& key) const;
  std::string text(const std::string& key) const;
  Vector vector(const std::string& key, int expected_size = -1) const;
  Matrix matrix(const std::string& key, int expected_rows = -1, int expected_cols = -1) const;
  [[noreturn]] void fail(const std::string& field, const std::string& problem) const;
  const std::string& file() const { return file_; }
  const cv::FileNode& node() const { return node_; }

 private:
  cv::FileNode node_;
  std::string file_, path_;
};

// Writes Eigen data as plain numeric sequences (vectors) or {rows, cols, data} maps.
void write_vector(cv::FileStorage& fs, const std::string& key, const Vector& v);
void write_matrix(cv::FileStorage& fs, const std::string& key, const Matrix& m);

// Value types <-> nodes. write_* emit a map under `key`; read_* read the map `r` is at.
void write_ranker(cv::FileStorage& fs, const std::string& key, const LinearRanker& r);
LinearRanker read_ranker(const ModelReader& r, int expected_dimension = -1);
void write_pca(cv::FileStorage& fs, const std::string& key, const Pca& p);
Pca read_pca(const ModelReader& r);
void write_regressor(cv::FileStorage& fs, const std::string& key, const StrengthRegressor& g);
StrengthRegressor read_regressor(const ModelReader& r, int expected_output_dimension = -1);

// Writes `path` atomically (temporary name, then rename) with the format header, calling
// body(fs) for the content. Throws std::runtime_error naming the file on I/O failure.
void save_model_file(const std::string& path, const std::string& format, int version,
                     const std::function<void(cv::FileStorage&)>& body);

// Opens `path`, checks `format`, 1 <= version <= max_version and the end marker, and
// calls body(root).
// Returns the file's version. A missing, truncated or unparsable file, a wrong format or
// version is a ModelFormatError.
int load_model_file(const std::string& path, const std::string& format, int max_version,
                    const std::function<void(const ModelReader& root, int version)>& body);

// Single-model convenience files: formats emotune.ranker, emotune.pca and
// emotune.strength_regressor, version 1, the model under the key ranker / pca / regressor.
void save_ranker(const std::string& path, const LinearRanker& r);
LinearRanker load_ranker(const std::string& path);
void save_regressor(const std::string& path, const StrengthRegressor& g);
StrengthRegressor load_regressor(const std::string& path);
void save_pca(const std::string& path, const Pca& p);
Pca load_pca(const std::string& path);

}  // namespace emotune
