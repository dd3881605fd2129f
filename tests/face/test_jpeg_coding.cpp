// JPEG outputs keep the input's coding: only the MCUs an edit changed are encoded again,
// every other pixel decodes as the input's, and the sampling, quantization, progressive
// mode, restart interval and EXIF orientation stay; damaged JPEG/PNG data is refused.
#include <gtest/gtest.h>

#include <filesystem>

#include <opencv2/imgproc.hpp>

#include "emotune/face/photo_io.h"
#include "../photo_support.h"
#include "../test_support.h"
#include "jpeg_fixtures.h"

namespace fs = std::filesystem;
using emotune::Photo;
using emotune::test::JpegCoding;

namespace {

fs::path fresh_dir(const std::string& name) {
  const fs::path dir = fs::temp_directory_path() / ("emotune_jpeg_" + name + "_" + std::to_string(::getpid()));
  fs::remove_all(dir);
  fs::create_directories(dir);
  return dir;
}

// A photo-like fixture: the sample photo's face and background, 200x168 (not a multiple
// of 16, so the right and bottom MCUs are partial).
cv::Mat sample_pixels() {
  return emotune::test::read_bgr(emotune::test::shipped("samples/astronaut.png"))(
                                 cv::Rect(80, 300, 200, 168))
      .clone();
}

// Stands in for a face warp: shifts and brightens the pixels of `area` (upright).
void edit_area(cv::Mat& pixels, const cv::Rect& area) {
  cv::Mat patch = pixels(area);
  cv::Mat shifted;
  const cv::Mat shift = (cv::Mat_<double>(2, 3) << 1, 0, 2.5, 0, 1, -1.5);
  cv::warpAffine(patch, shifted, shift, patch.size(), cv::INTER_LINEAR, cv::BORDER_REFLECT);
  shifted.convertTo(patch, -1, 1.0, 12.0);
}

// `area` (upright, in a photo of `upright` size) in the stored pixels of orientation 1 or
// 6 (stored = upright rotated counter-clockwise).
cv::Rect stored_rect(const cv::Rect& area, cv::Size upright, int orientation) {
  if (orientation == 1) return area;
  return {area.y, upright.width - area.x - area.width, area.height, area.width};
}

// `area` grown to whole MCUs of `mcu` pixels and by `ring` more, inside `image`.
cv::Rect mcu_cover(const cv::Rect& area, cv::Size mcu, cv::Size image, int ring) {
  const int x0 = area.x / mcu.width * mcu.width, y0 = area.y / mcu.height * mcu.height;
  const int x1 = (area.br().x + mcu.width - 1) / mcu.width * mcu.width;
  const int y1 = (area.br().y + mcu.height - 1) / mcu.height * mcu.height;
  return cv::Rect(cv::Point(x0 - ring, y0 - ring), cv::Point(x1 + ring, y1 + ring)) & cv::Rect(cv::Point(), image);
}

// The stored pixels of a JPEG file as photo_io decodes them, undoing orientation 6.
cv::Mat stored_pixels(const fs::path& file, int orientation) {
  cv::Mat upright = emotune::test::read_pixels(file);
  if (orientation == 1) return upright;
  cv::Mat stored;
  cv::rotate(upright, stored, cv::ROTATE_90_COUNTERCLOCKWISE);
  return stored;
}

struct Case {
  const char* name;
  JpegCoding coding;
  bool grey;
};

void PrintTo(const Case& c, std::ostream* out) { *out << c.name; }

class JpegKeepsCoding : public ::testing::TestWithParam<Case> {};

}  // namespace

TEST_P(JpegKeepsCoding, OnlyChangedMcusChange) {
  const Case& c = GetParam();
  const fs::path dir = fresh_dir(c.name);
  cv::Mat upright = sample_pixels();
  if (c.grey) cv::cvtColor(upright, upright, cv::COLOR_BGR2GRAY);
  cv::Mat stored = upright;
  if (c.coding.orientation == 6) cv::rotate(upright, stored, cv::ROTATE_90_COUNTERCLOCKWISE);
  const std::vector<unsigned char> input = emotune::test::make_jpeg(stored, c.coding);
  emotune::test::write_bytes(dir / "in.jpg", input);

  Photo photo = emotune::read_photo(dir / "in.jpg");
  ASSERT_EQ(photo.original_orientation, c.coding.orientation);
  ASSERT_EQ(photo.pixels.size(), upright.size());
  const cv::Rect area(70, 37, 41, 29);  // a "mouth", not MCU-aligned
  const cv::Mat before = photo.pixels.clone();
  edit_area(photo.pixels, area);
  const cv::Mat edited = photo.pixels.clone();
  emotune::write_photo(dir / "out.jpg", photo);

  const std::vector<unsigned char> output = emotune::test::read_bytes(dir / "out.jpg");
  const emotune::test::JpegHeader in_header = emotune::test::read_jpeg_header(input);
  const emotune::test::JpegHeader out_header = emotune::test::read_jpeg_header(output);
  EXPECT_EQ(out_header.width, in_header.width);  // stored orientation kept
  EXPECT_EQ(out_header.sampling, in_header.sampling);
  EXPECT_EQ(out_header.quant_tables, in_header.quant_tables);
  EXPECT_EQ(out_header.progressive, in_header.progressive);
  EXPECT_EQ(out_header.restart_interval, in_header.restart_interval);
  const Photo back = emotune::read_photo(dir / "out.jpg");
  EXPECT_EQ(back.original_orientation, c.coding.orientation);
  ASSERT_EQ(back.pixels.size(), upright.size());

  // Outside the MCUs the edit touched, every stored pixel is the input's. Subsampled
  // chroma is upsampled smoothly across MCU edges: one pixel around them may change too.
  const cv::Mat in_stored = stored_pixels(dir / "in.jpg", c.coding.orientation);
  const cv::Mat out_stored = stored_pixels(dir / "out.jpg", c.coding.orientation);
  const cv::Size mcu(8 * in_header.sampling[0].first, 8 * in_header.sampling[0].second);
  const bool subsampled = mcu != cv::Size(8, 8);
  const cv::Rect changed = mcu_cover(stored_rect(area, upright.size(), c.coding.orientation), mcu,
                                     in_stored.size(), subsampled ? 1 : 0);
  cv::Mat outside = cv::Mat::ones(in_stored.size(), CV_8U);
  outside(changed) = 0;
  cv::Mat differs;
  cv::compare(in_stored.reshape(1), out_stored.reshape(1), differs, cv::CMP_NE);
  if (in_stored.channels() == 3) {
    differs = differs.reshape(3);
    cv::cvtColor(differs, differs, cv::COLOR_BGR2GRAY);  // > 0 where any channel differs
  }
  EXPECT_EQ(cv::countNonZero(differs & outside), 0) << c.name << ": pixels changed outside the edited MCUs";
  EXPECT_GT(cv::countNonZero(differs), 0) << c.name << ": the edit was lost";
  // The edited area holds the edit (as close as the input's quality allows), not the input.
  EXPECT_LT(cv::norm(back.pixels(area), edited(area), cv::NORM_L1) / area.area() / edited.channels(), 6.0)
      << c.name;
  EXPECT_GT(cv::norm(back.pixels(area), before(area), cv::NORM_L1) / area.area() / edited.channels(), 8.0)
      << c.name;
  // A small edit changes the size by a few per cent at most.
  EXPECT_NEAR(static_cast<double>(output.size()) / input.size(), 1.0, 0.03) << c.name;
  fs::remove_all(dir);
}

INSTANTIATE_TEST_SUITE_P(
    Codings, JpegKeepsCoding,
    ::testing::Values(Case{"yuv444", {80, 1, 1, false, 0, 1}, false}, Case{"yuv422", {85, 2, 1, false, 0, 1}, false},
                      Case{"yuv420", {90, 2, 2, false, 0, 1}, false}, Case{"grey", {80, 1, 1, false, 0, 1}, true},
                      Case{"progressive", {80, 2, 2, true, 0, 1}, false},
                      Case{"restarts", {80, 2, 1, false, 3, 1}, false},
                      Case{"orientation6", {80, 2, 2, false, 0, 6}, false}),
    [](const ::testing::TestParamInfo<Case>& info) { return std::string(info.param.name); });

TEST(JpegCoding, UneditedPhotoIsCopiedLosslessly) {
  const fs::path dir = fresh_dir("unedited");
  emotune::test::write_bytes(dir / "in.jpg", emotune::test::make_jpeg(sample_pixels(), {80, 2, 2, false, 0, 1}));
  const Photo photo = emotune::read_photo(dir / "in.jpg");
  emotune::write_photo(dir / "out.jpg", photo);
  EXPECT_EQ(cv::norm(emotune::test::read_pixels(dir / "out.jpg"), photo.pixels, cv::NORM_INF), 0);
  fs::remove_all(dir);
}

TEST(JpegCoding, QualityAsksForAFullEncode) {
  const fs::path dir = fresh_dir("quality");
  emotune::test::write_bytes(dir / "in.jpg", emotune::test::make_jpeg(sample_pixels(), {80, 1, 1, false, 0, 1}));
  const Photo photo = emotune::read_photo(dir / "in.jpg");
  emotune::PhotoWriteSettings full;
  full.jpeg_quality = 60;
  emotune::write_photo(dir / "out.jpg", photo, full);
  const emotune::test::JpegHeader header = emotune::test::read_jpeg_header(emotune::test::read_bytes(dir / "out.jpg"));
  EXPECT_EQ(header.sampling[0], std::make_pair(2, 2));  // libjpeg's default 4:2:0, not the input's 4:4:4
  EXPECT_GT(cv::norm(emotune::test::read_pixels(dir / "out.jpg"), photo.pixels, cv::NORM_INF), 0);
  fs::remove_all(dir);
}

namespace {

std::vector<unsigned char> flipped_mid_file(std::vector<unsigned char> bytes) {
  for (std::size_t i = bytes.size() / 2; i < bytes.size() / 2 + 16; ++i) bytes[i] ^= 0xFF;
  return bytes;
}

}  // namespace

TEST(JpegCoding, DamagedDataIsRefusedNamingTheFile) {
  const fs::path dir = fresh_dir("damaged");
  const std::vector<unsigned char> jpeg = emotune::test::make_jpeg(sample_pixels(), {90, 2, 2, false, 0, 1});
  emotune::test::write_bytes(dir / "flipped.jpg", flipped_mid_file(jpeg));
  emotune::test::expect_read_refused(dir / "flipped.jpg", "'" + (dir / "flipped.jpg").string() + "': corrupt JPEG data (");
  emotune::test::write_bytes(dir / "cut.jpg", std::vector<unsigned char>(jpeg.begin(), jpeg.begin() + jpeg.size() / 2));
  emotune::test::expect_read_refused(dir / "cut.jpg", "'" + (dir / "cut.jpg").string() + "': truncated JPEG data (");

  emotune::test::write_pixels(dir / "good.png", sample_pixels());
  const std::vector<unsigned char> png = emotune::test::read_bytes(dir / "good.png");
  emotune::test::write_bytes(dir / "flipped.png", flipped_mid_file(png));
  emotune::test::expect_read_refused(dir / "flipped.png", "'" + (dir / "flipped.png").string() + "': corrupt PNG data (");
  emotune::test::write_bytes(dir / "cut.png", std::vector<unsigned char>(png.begin(), png.begin() + png.size() / 2));
  emotune::test::expect_read_refused(dir / "cut.png", "'" + (dir / "cut.png").string() + "': corrupt PNG data (");
  fs::remove_all(dir);
}

TEST(JpegCoding, WarningsAreReturnedNotPrinted) {
  const fs::path dir = fresh_dir("warnings");
  std::vector<unsigned char> jpeg = emotune::test::make_jpeg(sample_pixels(), {90, 2, 2, false, 0, 1});
  // The JFIF APP0 marker's major version (bytes: FF D8 FF E0 len len 'J' 'F' 'I' 'F' 0 major).
  ASSERT_EQ(jpeg[6], 'J');
  jpeg[11] = 2;
  emotune::test::write_bytes(dir / "jfif2.jpg", jpeg);
  testing::internal::CaptureStderr();
  const Photo photo = emotune::read_photo(dir / "jfif2.jpg");
  EXPECT_EQ(testing::internal::GetCapturedStderr(), "");
  ASSERT_EQ(photo.warnings.size(), 1u);
  EXPECT_NE(photo.warnings[0].find("JPEG: Warning: unknown JFIF revision number 2."), std::string::npos)
      << photo.warnings[0];
  fs::remove_all(dir);
}
