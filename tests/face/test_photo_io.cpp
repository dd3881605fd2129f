// Photo I/O: formats, depth/channels/alpha kept, EXIF orientation, metadata carried,
// bad files refused with the file named, atomic writes.
#include <gtest/gtest.h>
#include <signal.h>
#include <sys/resource.h>

#include <filesystem>
#include <fstream>

#include <opencv2/imgproc.hpp>

#include "emotune/face/photo_io.h"
#include "../photo_support.h"
#include "../test_support.h"

namespace fs = std::filesystem;
using emotune::Photo;
using emotune::PhotoError;
using emotune::test::fixture;

namespace {

fs::path edit_fixture(const std::string& name) { return fixture("face_edit/" + name); }

fs::path fresh_dir(const std::string& name) {
  const fs::path dir = fs::temp_directory_path() / ("emotune_photo_io_" + name + "_" + std::to_string(::getpid()));
  fs::remove_all(dir);
  fs::create_directories(dir);
  return dir;
}

double max_difference(const cv::Mat& a, const cv::Mat& b) {
  if (a.size() != b.size() || a.type() != b.type()) return 1e9;
  return cv::norm(a, b, cv::NORM_INF);
}


}  // namespace

TEST(PhotoIo, ReadsEveryFormatWithItsDepthAndChannels) {
  const Photo pattern = emotune::read_photo(edit_fixture("pattern.png"));
  ASSERT_EQ(pattern.pixels.type(), CV_8UC3);
  EXPECT_EQ(pattern.pixels.at<cv::Vec3b>(0, 0), cv::Vec3b(0, 0, 255));  // red stays red in BGR order
  EXPECT_TRUE(pattern.warnings.empty());
  EXPECT_EQ(emotune::read_photo(edit_fixture("grey.png")).pixels.type(), CV_8UC1);
  EXPECT_EQ(emotune::read_photo(edit_fixture("grey.jpg")).pixels.type(), CV_8UC1);
  EXPECT_EQ(emotune::read_photo(edit_fixture("rgba16.png")).pixels.type(), CV_16UC4);
  const Photo webp = emotune::read_photo(edit_fixture("alpha.webp"));
  ASSERT_EQ(webp.pixels.type(), CV_8UC4);
  EXPECT_EQ(webp.pixels.at<cv::Vec4b>(0, 20)[3], 100);
  EXPECT_EQ(webp.pixels.at<cv::Vec4b>(0, 2)[3], 255);
}

TEST(PhotoIo, AppliesExifOrientation) {
  const cv::Mat pattern = emotune::test::read_pixels(edit_fixture("pattern.png"));
  ASSERT_EQ(pattern.size(), cv::Size(24, 16));  // the stored pixels of rotated_6.jpg are 16x24
  const Photo jpeg = emotune::read_photo(edit_fixture("rotated_6.jpg"));
  EXPECT_EQ(jpeg.original_orientation, 6);
  ASSERT_EQ(jpeg.pixels.size(), pattern.size());
  EXPECT_LT(cv::norm(jpeg.pixels, pattern, cv::NORM_L1) / pattern.total(), 15);  // lossy JPEG
  const Photo tiff = emotune::read_photo(edit_fixture("rotated_8.tif"));
  EXPECT_EQ(tiff.original_orientation, 8);
  EXPECT_EQ(max_difference(tiff.pixels, pattern), 0);
}

TEST(PhotoIo, RoundTripsKeepDepthAlphaAndGrey) {
  const fs::path dir = fresh_dir("roundtrip");
  for (const char* name : {"rgba16.png", "grey.png", "pattern.png"}) {
    for (const char* ext : {".png", ".tif"}) {
      const Photo in = emotune::read_photo(edit_fixture(name));
      const fs::path out = dir / (std::string(name) + ext);
      emotune::write_photo(out, in);
      EXPECT_EQ(max_difference(emotune::read_photo(out).pixels, in.pixels), 0) << out;
    }
  }
  const Photo alpha = emotune::read_photo(edit_fixture("alpha.webp"));
  emotune::write_photo(dir / "alpha.webp", alpha, {95, 101, 3, false});  // lossless WebP
  EXPECT_EQ(max_difference(emotune::read_photo(dir / "alpha.webp").pixels, alpha.pixels), 0);
  // JPEG holds 8-bit without alpha: 16-bit BGRA becomes 8-bit BGR.
  emotune::write_photo(dir / "rgba16.jpg", emotune::read_photo(edit_fixture("rgba16.png")));
  EXPECT_EQ(emotune::read_photo(dir / "rgba16.jpg").pixels.type(), CV_8UC3);
  fs::remove_all(dir);
}

TEST(PhotoIo, CarriesMetadataWithOrientationReset) {
  const fs::path dir = fresh_dir("metadata");
  const Photo in = emotune::read_photo(edit_fixture("rotated_6.jpg"));
  EXPECT_FALSE(in.metadata.exif.empty());
  EXPECT_NE(in.metadata.xmp.find("Emotune fixture"), std::string::npos);
  EXPECT_EQ(in.metadata.icc.size(), 132u);
  for (const char* ext : {".jpg", ".png", ".tif", ".webp"}) {
    const fs::path out = dir / (std::string("carried") + ext);
    emotune::write_photo(out, in);
    const Photo back = emotune::read_photo(out);
    // A JPEG keeps the source's stored pixels and orientation tag; other formats are
    // written upright, and their tag says so.
    EXPECT_EQ(back.original_orientation, std::string(ext) == ".jpg" ? 6 : 1) << ext;
    EXPECT_EQ(back.pixels.size(), in.pixels.size()) << ext;
    EXPECT_NE(back.metadata.xmp.find("Emotune fixture"), std::string::npos) << ext;
    const std::string exif(back.metadata.exif.begin(), back.metadata.exif.end());
    EXPECT_NE(exif.find("Emotune fixture"), std::string::npos) << ext << ": Artist tag lost";
    EXPECT_EQ(back.metadata.icc, in.metadata.icc) << ext;
  }
  fs::remove_all(dir);
}

TEST(PhotoIo, RefusesBadFilesNamingThem) {
  emotune::test::expect_read_refused(edit_fixture("empty.jpg"), "empty file");
  emotune::test::expect_read_refused(edit_fixture("not_an_image.jpg"), "not an image");
  emotune::test::expect_read_refused(edit_fixture("truncated.jpg"), "truncated");
  emotune::test::expect_read_refused(edit_fixture("corrupt.png"), "corrupt");
  emotune::test::expect_read_refused(edit_fixture("huge.png"), "100000x100000");
  emotune::test::expect_read_refused(edit_fixture("no_such_file.png"), "no such file");
  emotune::test::expect_read_refused(fixture("face_edit"), "folder");
  // A RIFF size of 4 GiB: exiv2's WebP metadata reader throws std::overflow_error, not
  // an Exiv2 error (found by fuzz_photo).
  emotune::test::expect_read_refused(edit_fixture("overflowing_riff_size.webp"), "corrupt WebP data");
}

TEST(PhotoIo, RefusesOverLimitBeforeDecoding) {
  emotune::PhotoReadSettings small;
  small.max_pixels = 100;  // pattern.png has 384
  EXPECT_THROW(emotune::read_photo(edit_fixture("pattern.png"), small), PhotoError);
}

TEST(PhotoIo, WriteRefusesBadDestinationsAndLeavesNothing) {
  const fs::path dir = fresh_dir("destinations");
  const Photo photo = emotune::read_photo(edit_fixture("pattern.png"));
  // Missing folder, and a "folder" that is a regular file (root ignores permission bits,
  // so this is the portable read-only case).
  EXPECT_THROW(emotune::write_photo(dir / "missing" / "out.png", photo), PhotoError);
  std::ofstream(dir / "plain_file") << "x";
  EXPECT_THROW(emotune::write_photo(dir / "plain_file" / "out.png", photo), PhotoError);
  EXPECT_THROW(emotune::write_photo(dir / "out.gif", photo), PhotoError);
  // Existing output: kept unless overwrite.
  emotune::write_photo(dir / "out.png", photo);
  EXPECT_THROW(emotune::write_photo(dir / "out.png", photo), PhotoError);
  emotune::PhotoWriteSettings overwrite;
  overwrite.overwrite = true;
  EXPECT_NO_THROW(emotune::write_photo(dir / "out.png", photo, overwrite));
  std::size_t files = 0;
  for (const auto& entry : fs::directory_iterator(dir)) files += entry.is_regular_file();
  EXPECT_EQ(files, 2u);  // plain_file and out.png: no temporary left behind
  fs::remove_all(dir);
}

TEST(PhotoIo, DiskFullStyleWriteErrorLeavesNoFile) {
  const fs::path dir = fresh_dir("diskfull");
  cv::Mat noise(300, 300, CV_8UC3);
  cv::randu(noise, 0, 255);
  Photo photo;
  photo.pixels = noise;
  // A file size limit makes write() fail with EFBIG part way, like a full disk.
  rlimit old_limit{};
  ASSERT_EQ(getrlimit(RLIMIT_FSIZE, &old_limit), 0);
  signal(SIGXFSZ, SIG_IGN);
  rlimit small = old_limit;
  small.rlim_cur = 4096;
  ASSERT_EQ(setrlimit(RLIMIT_FSIZE, &small), 0);
  std::string message;
  try {
    emotune::write_photo(dir / "full.png", photo);
  } catch (const PhotoError& e) {
    message = e.what();
  }
  setrlimit(RLIMIT_FSIZE, &old_limit);
  signal(SIGXFSZ, SIG_DFL);
  EXPECT_NE(message.find("full.png"), std::string::npos) << message;
  EXPECT_NE(message.find("write failed"), std::string::npos) << message;
  EXPECT_TRUE(fs::is_empty(dir)) << "a partial or temporary file was left";
  fs::remove_all(dir);
}
