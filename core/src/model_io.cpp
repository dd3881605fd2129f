#include "emotune/core/model_io.h"

#include "emotune/core/safe_file.h"

#include <cerrno>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <limits>

#include <opencv2/core.hpp>

#include "model_text_check.h"

namespace emotune {
namespace {

// Written after the body: a file cut short anywhere lacks it, even where the cut
// leaves valid YAML behind.
constexpr const char* kEndMarker = "end_of_model";

constexpr const char* kRankerFormat = "emotune.ranker";
constexpr const char* kPcaFormat = "emotune.pca";
constexpr const char* kRegressorFormat = "emotune.strength_regressor";

std::string join(const std::string& path, const std::string& field) {
  if (path.empty()) return field;
  if (field.empty()) return path;
  return path + "." + field;
}

void require_finite(const double* data, Eigen::Index count, const std::string& key) {
  for (Eigen::Index i = 0; i < count; ++i)
    if (!std::isfinite(data[i])) throw InvalidArgument("model writer: " + key + " has non-finite values");
}

void write_values(cv::FileStorage& fs, const double* data, Eigen::Index count) {
  fs << "[:";
  for (Eigen::Index i = 0; i < count; ++i) fs << data[i];  // %.16e: exact round trip
  fs << "]";
}

int storage_format(const std::string& path) {
  const std::string ext = std::filesystem::path(path).extension().string();
  if (ext == ".json") return cv::FileStorage::FORMAT_JSON;
  if (ext == ".xml") return cv::FileStorage::FORMAT_XML;
  return cv::FileStorage::FORMAT_YAML;
}

void check_model_size(const std::string& file, std::uintmax_t bytes) {
  if (bytes == 0) throw ModelFormatError(file, "", "empty file");
  if (bytes > static_cast<std::uintmax_t>(kMaxModelFileBytes))
    throw ModelFormatError(file, "", std::to_string(bytes) + " bytes, more than a model file may have (" +
                                         std::to_string(kMaxModelFileBytes) + ")");
}

}  // namespace

namespace {

// A sequence's length as an int, checked as 64-bit rather than wrapped.
int checked_count(const ModelReader& r, std::size_t count) {
  if (count > static_cast<std::size_t>(std::numeric_limits<int>::max()))
    r.fail("", std::to_string(count) + " elements, more than a model field may have");
  return static_cast<int>(count);
}

}  // namespace

// ---- ModelReader --------------------------------------------------------------------

ModelReader::ModelReader(const cv::FileNode& node, std::string file, std::string path)
    : node_(node), file_(std::move(file)), path_(std::move(path)) {}

void ModelReader::fail(const std::string& field, const std::string& problem) const {
  throw ModelFormatError(file_, join(path_, field), problem);
}

bool ModelReader::has(const std::string& key) const { return node_.isMap() && !node_[key].empty(); }

ModelReader ModelReader::child(const std::string& key) const {
  if (!node_.isMap()) fail("", "expected a map of fields");
  const cv::FileNode value = node_[key];
  if (value.empty()) fail(key, "missing");
  return ModelReader(value, file_, join(path_, key));
}

int ModelReader::size() const {
  if (!node_.isSeq()) fail("", "expected a sequence");
  return checked_count(*this, node_.size());
}

ModelReader ModelReader::element(int index) const {
  const int count = size();
  if (index < 0 || index >= count)
    fail("", "element " + std::to_string(index) + " requested, sequence has " + std::to_string(count));
  return ModelReader(node_[index], file_, path_ + "[" + std::to_string(index) + "]");
}

double ModelReader::real(const std::string& key) const {
  const ModelReader value = child(key);
  if (!value.node_.isReal() && !value.node_.isInt()) value.fail("", "expected a number");
  const double v = value.node_.real();
  if (!std::isfinite(v)) value.fail("", "value is not finite");
  return v;
}

int ModelReader::integer(const std::string& key) const {
  const ModelReader value = child(key);
  if (!value.node_.isInt()) value.fail("", "expected an integer");
  return static_cast<int>(value.node_);
}

std::string ModelReader::text(const std::string& key) const {
  const ModelReader value = child(key);
  if (!value.node_.isString()) value.fail("", "expected text");
  return value.node_.string();
}

Vector ModelReader::vector(const std::string& key, int expected_size) const {
  const ModelReader value = child(key);
  if (!value.node_.isSeq()) value.fail("", "expected a sequence of numbers");
  const int count = checked_count(value, value.node_.size());
  if (expected_size >= 0 && count != expected_size)
    value.fail("", "expected " + std::to_string(expected_size) + " values, found " + std::to_string(count));
  Vector out(count);
  int i = 0;
  for (auto it = value.node_.begin(); it != value.node_.end(); ++it, ++i) {
    const cv::FileNode item = *it;
    if (!item.isReal() && !item.isInt()) value.fail("", "value " + std::to_string(i) + " is not a number");
    out[i] = item.real();
    if (!std::isfinite(out[i])) value.fail("", "value " + std::to_string(i) + " is not finite");
  }
  return out;
}

Matrix ModelReader::matrix(const std::string& key, int expected_rows, int expected_cols) const {
  const ModelReader value = child(key);
  const int rows = value.integer("rows"), cols = value.integer("cols");
  if (rows < 0 || cols < 0) value.fail("", "negative shape " + std::to_string(rows) + "x" + std::to_string(cols));
  if ((expected_rows >= 0 && rows != expected_rows) || (expected_cols >= 0 && cols != expected_cols))
    value.fail("", "expected shape " + (expected_rows >= 0 ? std::to_string(expected_rows) : std::string("any")) +
                       "x" + (expected_cols >= 0 ? std::to_string(expected_cols) : std::string("any")) +
                       ", found " + std::to_string(rows) + "x" + std::to_string(cols));
  const std::int64_t count = static_cast<std::int64_t>(rows) * cols;
  if (count > std::numeric_limits<int>::max()) value.fail("", "shape too large");
  const Vector data = value.vector("data", static_cast<int>(count));
  return Eigen::Map<const Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>>(data.data(), rows,
                                                                                                 cols);
}

// ---- Writers ---------------------------------------------------------------------------

void write_vector(cv::FileStorage& fs, const std::string& key, const Vector& v) {
  require_finite(v.data(), v.size(), key);
  fs << key;
  write_values(fs, v.data(), v.size());
}

void write_matrix(cv::FileStorage& fs, const std::string& key, const Matrix& m) {
  require_finite(m.data(), m.size(), key);
  const Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor> row_major = m;
  fs << key << "{" << "rows" << static_cast<int>(m.rows()) << "cols" << static_cast<int>(m.cols()) << "data";
  write_values(fs, row_major.data(), row_major.size());
  fs << "}";
}

// ---- Value types ------------------------------------------------------------------------

void write_ranker(cv::FileStorage& fs, const std::string& key, const LinearRanker& r) {
  fs << key << "{" << "dimension" << r.dimension();
  write_vector(fs, "weights", r.weights);
  fs << "score_mean" << r.score_mean << "score_std" << r.score_std << "}";
}

LinearRanker read_ranker(const ModelReader& r, int expected_dimension) {
  LinearRanker ranker;
  const int dimension = r.integer("dimension");
  if (dimension < 1) r.fail("dimension", "must be at least 1, found " + std::to_string(dimension));
  if (expected_dimension >= 0 && dimension != expected_dimension)
    r.fail("dimension", "expected " + std::to_string(expected_dimension) + ", found " + std::to_string(dimension));
  ranker.weights = r.vector("weights", dimension);
  ranker.score_mean = r.real("score_mean");
  ranker.score_std = r.real("score_std");
  if (!(ranker.score_std > 0.0)) r.fail("score_std", "must be positive");
  return ranker;
}

void write_pca(cv::FileStorage& fs, const std::string& key, const Pca& p) {
  fs << key << "{" << "input_dimension" << p.input_dimension() << "output_dimension" << p.output_dimension();
  write_vector(fs, "mean", p.mean);
  write_matrix(fs, "components", p.components);
  write_vector(fs, "explained_variance", p.explained_variance);
  fs << "total_variance" << p.total_variance << "}";
}

Pca read_pca(const ModelReader& r) {
  Pca p;
  const int d = r.integer("input_dimension"), k = r.integer("output_dimension");
  if (d < 1) r.fail("input_dimension", "must be at least 1, found " + std::to_string(d));
  if (k < 1 || k > d)
    r.fail("output_dimension", "must be in [1, " + std::to_string(d) + "], found " + std::to_string(k));
  p.mean = r.vector("mean", d);
  p.components = r.matrix("components", d, k);
  if (!(p.components.transpose() * p.components).isIdentity(1e-6))
    r.fail("components", "columns are not orthonormal");
  p.explained_variance = r.vector("explained_variance", k);
  if ((p.explained_variance.array() < 0.0).any()) r.fail("explained_variance", "negative variance");
  p.total_variance = r.real("total_variance");
  if (p.total_variance < 0.0) r.fail("total_variance", "negative variance");
  return p;
}

void write_regressor(cv::FileStorage& fs, const std::string& key, const StrengthRegressor& g) {
  const bool mlp = g.kind == StrengthRegressor::Kind::Mlp;
  fs << key << "{" << "kind" << (mlp ? "mlp" : "linear") << "output_dimension" << g.output_dimension()
     << "hidden_units" << (mlp ? static_cast<int>(g.W1.size()) : 0) << "input_mean" << g.input_mean << "input_std"
     << g.input_std << "s_min" << g.s_min << "s_max" << g.s_max;
  write_vector(fs, "output_mean", g.output_mean);
  write_vector(fs, "output_std", g.output_std);
  write_vector(fs, "W1", mlp ? g.W1 : Vector());
  write_vector(fs, "b1", mlp ? g.b1 : Vector());
  write_matrix(fs, "W2", g.W2);
  write_vector(fs, "b2", g.b2);
  fs << "}";
}

StrengthRegressor read_regressor(const ModelReader& r, int expected_output_dimension) {
  StrengthRegressor g;
  const std::string kind = r.text("kind");
  if (kind == "mlp")
    g.kind = StrengthRegressor::Kind::Mlp;
  else if (kind == "linear")
    g.kind = StrengthRegressor::Kind::Linear;
  else
    r.fail("kind", "expected mlp or linear, found '" + kind + "'");
  const bool mlp = g.kind == StrengthRegressor::Kind::Mlp;
  const int D = r.integer("output_dimension");
  if (D < 1) r.fail("output_dimension", "must be at least 1, found " + std::to_string(D));
  if (expected_output_dimension >= 0 && D != expected_output_dimension)
    r.fail("output_dimension",
           "expected " + std::to_string(expected_output_dimension) + ", found " + std::to_string(D));
  const int H = r.integer("hidden_units");
  if (mlp ? H < 1 : H != 0)
    r.fail("hidden_units", (mlp ? "must be at least 1" : "must be 0 for a linear map") +
                               std::string(", found ") + std::to_string(H));
  g.input_mean = r.real("input_mean");
  g.input_std = r.real("input_std");
  if (!(g.input_std > 0.0)) r.fail("input_std", "must be positive");
  g.s_min = r.real("s_min");
  g.s_max = r.real("s_max");
  if (g.s_min > g.s_max) r.fail("s_max", "below s_min");
  g.output_mean = r.vector("output_mean", D);
  g.output_std = r.vector("output_std", D);
  if (!(g.output_std.array() > 0.0).all()) r.fail("output_std", "values must be positive");
  g.W1 = r.vector("W1", H);
  g.b1 = r.vector("b1", H);
  g.W2 = r.matrix("W2", D, mlp ? H : 1);
  g.b2 = r.vector("b2", D);
  return g;
}

// ---- Files ----------------------------------------------------------------------------

void save_model_file(const std::string& path, const std::string& format, int version,
                     const std::function<void(cv::FileStorage&)>& body) {
  // Built in memory first: a failing body leaves no file behind.
  cv::FileStorage fs(".yml", cv::FileStorage::WRITE | cv::FileStorage::MEMORY | storage_format(path));
  fs << "format" << format << "version" << version;
  body(fs);
  fs << kEndMarker << 1;
  const std::string text = fs.releaseAndGetString();

  write_file_atomically(path, text, true);  // whether a file may be replaced is the caller's rule
}

namespace {

// The size of `path` after checking that it is a regular file a model may be.
std::uintmax_t checked_model_file_size(const std::string& path) {
  const std::string problem = input_file_problem(path);  // no pipe or device is ever opened
  if (!problem.empty()) throw ModelFormatError(path, "", problem);
  std::error_code error;
  const std::uintmax_t size = std::filesystem::file_size(path, error);
  if (error) throw ModelFormatError(path, "", "cannot read its size (" + error.message() + ")");
  check_model_size(path, size);  // before reading it into memory
  return size;
}

std::ifstream open_model_file(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw ModelFormatError(path, "", std::string("cannot open (") + std::strerror(errno) + ")");
  return in;
}

// The whole of the model file `path`.
std::string read_model_text(const std::string& path) {
  const std::uintmax_t size = checked_model_file_size(path);
  std::ifstream in = open_model_file(path);
  std::string text(static_cast<std::size_t>(size), '\0');
  in.read(text.data(), static_cast<std::streamsize>(size));
  text.resize(static_cast<std::size_t>(in.gcount()));  // a file shrinking meanwhile reads as cut short
  if (in.bad()) throw ModelFormatError(path, "", "read error");
  return text;
}

// `text` (named `name` in errors) parsed by OpenCV, after the checks OpenCV's parser needs.
cv::FileStorage open_model_text(const std::string& text, const std::string& name) {
  check_model_size(name, text.size());
  detail::check_model_text(text, name);
  cv::FileStorage fs;
  try {
    fs.open(text, cv::FileStorage::READ | cv::FileStorage::MEMORY | storage_format(name));
  } catch (const cv::Exception& e) {
    // OpenCV's parsers put "<file>(<line>): <problem>" into func and a short tag into err.
    const std::string detail = e.func.find("): ") != std::string::npos ? e.func : e.err;
    throw ModelFormatError(name, "", "not a readable model file (" + detail + ")");
  } catch (const std::exception& e) {
    // OpenCV's parser lets standard exceptions through (std::length_error for a string
    // longer than it can hold): a file it cannot read, whatever the reason.
    throw ModelFormatError(name, "", std::string("not a readable model file (") + e.what() + ")");
  }
  if (!fs.isOpened()) throw ModelFormatError(name, "", "not a readable model file");
  return fs;
}

// The format and version of the file at `root`, checked.
int checked_version(const ModelReader& root, const std::string& format, int max_version) {
  if (!root.node().isMap()) root.fail("", "not a map of fields");
  const std::string found_format = root.text("format");
  if (found_format != format) root.fail("format", "expected '" + format + "', found '" + found_format + "'");
  const int version = root.integer("version");
  if (version < 1 || version > max_version)
    root.fail("version", "expected 1.." + std::to_string(max_version) + ", found " + std::to_string(version));
  return version;
}

}  // namespace

int load_model_file(const std::string& path, const std::string& format, int max_version,
                    const std::function<void(const ModelReader& root, int version)>& body) {
  return parse_model_text(read_model_text(path), path, format, max_version, body);
}

int parse_model_text(const std::string& text, const std::string& name, const std::string& format, int max_version,
                     const std::function<void(const ModelReader& root, int version)>& body) {
  cv::FileStorage fs = open_model_text(text, name);
  const ModelReader root(fs.root(), name, "");
  const int version = checked_version(root, format, max_version);
  if (!root.has(kEndMarker)) root.fail(kEndMarker, "missing: the file is truncated");
  body(root, version);
  return version;
}

int load_model_header(const std::string& path, const std::string& format, int max_version,
                      const std::function<void(const ModelReader& header, int version)>& body) {
  // YAML's top-level scalars come one per line, "key: value"; the first line without a
  // value (a map or sequence follows) or indented ends them. Other formats are read whole.
  std::string text;
  if (storage_format(path) == cv::FileStorage::FORMAT_YAML) {
    checked_model_file_size(path);
    std::ifstream in = open_model_file(path);
    int lines = 0;
    for (std::string line; lines < 64 && std::getline(in, line); ++lines) {
      const std::size_t colon = line.find(": ");
      const std::size_t value = colon == std::string::npos ? colon : line.find_first_not_of(' ', colon + 1);
      const bool scalar = !line.empty() && line[0] != ' ' && value != std::string::npos &&
                          line[value] != '[' && line[value] != '{';
      if (lines >= 2 && !scalar) break;  // the first two are "%YAML:1.0" and "---"
      text += line + "\n";
    }
  } else {
    text = read_model_text(path);
  }
  cv::FileStorage fs = open_model_text(text, path);
  const ModelReader root(fs.root(), path, "");
  const int version = checked_version(root, format, max_version);
  body(root, version);
  return version;
}

namespace {

// A file holding one value type under `key`, version 1.
template <class Model, class Write>
void save_single(const std::string& path, const char* format, const char* key, const Model& model, Write write) {
  save_model_file(path, format, 1, [&](cv::FileStorage& fs) { write(fs, key, model); });
}

template <class Model, class Read>
Model load_single(const std::string& path, const char* format, const char* key, Read read) {
  Model out;
  load_model_file(path, format, 1, [&](const ModelReader& root, int) { out = read(root.child(key)); });
  return out;
}

}  // namespace

void save_ranker(const std::string& path, const LinearRanker& r) {
  save_single(path, kRankerFormat, "ranker", r, write_ranker);
}

LinearRanker load_ranker(const std::string& path) {
  return load_single<LinearRanker>(path, kRankerFormat, "ranker", [](const ModelReader& r) { return read_ranker(r); });
}

void save_regressor(const std::string& path, const StrengthRegressor& g) {
  save_single(path, kRegressorFormat, "regressor", g, write_regressor);
}

StrengthRegressor load_regressor(const std::string& path) {
  return load_single<StrengthRegressor>(path, kRegressorFormat, "regressor",
                                        [](const ModelReader& r) { return read_regressor(r); });
}

void save_pca(const std::string& path, const Pca& p) { save_single(path, kPcaFormat, "pca", p, write_pca); }

Pca load_pca(const std::string& path) { return load_single<Pca>(path, kPcaFormat, "pca", read_pca); }

}  // namespace emotune
