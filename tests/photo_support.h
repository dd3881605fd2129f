#pragma once
// Helpers for tests that read or write photos as plain pixels, through photo_io (the
// product's own codecs).
#include <gtest/gtest.h>

#include <filesystem>
#include <string>

#include <opencv2/imgproc.hpp>

#include "emotune/face/photo_io.h"

namespace emotune::test {

// The pixels of `file` as photo_io reads them (upright, depth and channels kept).
inline cv::Mat read_pixels(const std::filesystem::path& file) { return read_photo(file).pixels; }

// The pixels of `file` as 8-bit BGR (as the landmark detector's colour input).
inline cv::Mat read_bgr(const std::filesystem::path& file) {
  cv::Mat pixels = read_pixels(file);
  if (pixels.depth() == CV_16U) pixels.convertTo(pixels, CV_8U, 1.0 / 257.0);
  if (pixels.channels() == 1) cv::cvtColor(pixels, pixels, cv::COLOR_GRAY2BGR);
  if (pixels.channels() == 4) cv::cvtColor(pixels, pixels, cv::COLOR_BGRA2BGR);
  return pixels;
}

// The pixels of `file` in 8-bit grey, as the landmark cache reads photos.
inline cv::Mat read_grey(const std::filesystem::path& file) {
  PhotoReadSettings grey;
  grey.grey = true;
  return read_photo(file, grey).pixels;
}

// Writes `pixels` to `file` (format from its extension), replacing it.
inline void write_pixels(const std::filesystem::path& file, const cv::Mat& pixels) {
  Photo photo;
  photo.pixels = pixels;
  PhotoWriteSettings settings;
  settings.overwrite = true;
  write_photo(file, photo, settings);
}

// Expects read_photo(file) to throw a PhotoError whose message names `file` and contains
// `problem`.
inline void expect_read_refused(const std::filesystem::path& file, const std::string& problem) {
  try {
    read_photo(file);
    ADD_FAILURE() << "read " << file << " without error";
  } catch (const PhotoError& e) {
    const std::string message = e.what();
    EXPECT_NE(message.find(file.string()), std::string::npos) << message;
    EXPECT_NE(message.find(problem), std::string::npos) << message;
  }
}

}  // namespace emotune::test
