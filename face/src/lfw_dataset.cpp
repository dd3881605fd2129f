#include "emotune/face/lfw_dataset.h"

#include <algorithm>
#include <charconv>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <stdexcept>

#include "emotune/core/safe_file.h"

namespace emotune {
namespace fs = std::filesystem;

namespace {

std::vector<std::string> split(const std::string& line, char sep) {
  std::vector<std::string> out;
  std::string field;
  std::istringstream in(line);
  while (std::getline(in, field, sep)) {
    if (!field.empty() && field.back() == '\r') field.pop_back();
    out.push_back(field);
  }
  return out;
}

// The whole of `text` as a number (a trailing CR already removed), or false.
template <typename T>
bool parse_whole(const std::string& text, T& value) {
  const char* end = text.data() + text.size();
  const auto result = std::from_chars(text.data(), end, value);
  return result.ec == std::errc() && result.ptr == end && !text.empty();
}

std::ifstream open_or_throw(const std::string& path) {
  check_input_file(path);  // a folder or pipe is named, never opened
  std::ifstream in(path);
  if (!in) throw std::runtime_error(path + ": cannot open");
  return in;
}

std::string lfw_relative_path(const std::string& person, int number) {
  char name[16];
  std::snprintf(name, sizeof name, "_%04d.jpg", number);
  return person + "/" + person + name;
}

}  // namespace

std::vector<std::string> list_lfw_images(const std::string& lfw_dir) {
  const fs::path images = fs::path(lfw_dir) / "images";
  std::vector<std::string> files;
  std::error_code ec;
  for (auto it = fs::recursive_directory_iterator(images, ec); !ec && it != fs::recursive_directory_iterator();
       it.increment(ec)) {
    if (it->is_regular_file() && it->path().extension() == ".jpg")
      files.push_back(fs::relative(it->path(), images).generic_string());
  }
  if (files.empty()) throw std::runtime_error(images.string() + ": no LFW images (*.jpg) found");
  std::sort(files.begin(), files.end());
  return files;
}

std::string lfw_person(const std::string& relative_path) {
  return relative_path.substr(0, relative_path.find('/'));
}

std::unordered_map<std::string, double> read_kumar_attribute(const std::string& tsv_path,
                                                             const std::string& column) {
  std::ifstream in = open_or_throw(tsv_path);
  std::string line;
  if (!std::getline(in, line)) throw std::runtime_error(tsv_path + ": empty file");
  const std::vector<std::string> header = split(line, '\t');
  if (header.size() < 3 || header[0] != "person" || header[1] != "imagenum")
    throw std::runtime_error(tsv_path + ": expected the columns person, imagenum, attributes...");
  const auto col = std::find(header.begin(), header.end(), column);
  if (col == header.end() || col - header.begin() < 2)
    throw std::runtime_error(tsv_path + ": no attribute column '" + column + "'");
  const std::size_t c = static_cast<std::size_t>(col - header.begin());
  std::unordered_map<std::string, double> values;
  for (int row = 2; std::getline(in, line); ++row) {
    if (line.empty()) continue;
    const std::vector<std::string> f = split(line, '\t');
    if (f.size() <= c) throw std::runtime_error(tsv_path + ": line " + std::to_string(row) + " is too short");
    double v = 0.0;
    int imagenum = 0;
    if (!parse_whole(f[c], v) || !parse_whole(f[1], imagenum))
      throw FormatError(tsv_path, "line " + std::to_string(row), "bad number in '" + column + "' or imagenum");
    values[lfw_relative_path(f[0], imagenum)] = v;
  }
  return values;
}

std::unordered_map<std::string, std::string> read_expressions(const std::string& csv_path) {
  std::ifstream in = open_or_throw(csv_path);
  std::string line;
  if (!std::getline(in, line) || split(line, ',') != std::vector<std::string>{"image", "emotion"})
    throw std::runtime_error(csv_path + ": expected the header 'image,emotion'");
  std::unordered_map<std::string, std::string> labels;
  for (int row = 2; std::getline(in, line); ++row) {
    if (line.empty() || line == "\r") continue;
    const std::vector<std::string> f = split(line, ',');
    const std::size_t number = f.size() == 2 ? f[0].rfind('_') : std::string::npos;
    if (number == std::string::npos || number == 0)
      throw std::runtime_error(csv_path + ": line " + std::to_string(row) + ": expected '<Name>_NNNN.jpg,<emotion>'");
    labels[f[0].substr(0, number) + "/" + f[0]] = f[1];
  }
  return labels;
}

}  // namespace emotune
