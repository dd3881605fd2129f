// Generates the photo I/O fixtures in this folder (kept for the record; not built by CMake):
//   g++ -std=c++17 make_fixtures.cpp $(pkg-config --cflags --libs opencv4 exiv2) -o make_fixtures
//   ./make_fixtures <this folder>
// pattern.png is the upright reference; every other file is derived from it.
#include <fstream>
#include <string>
#include <vector>

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#pragma GCC diagnostic ignored "-Wdeprecated-declarations"
#include <exiv2/exiv2.hpp>

static void save_bytes(const std::string& file, const std::vector<unsigned char>& bytes) {
  std::ofstream(file, std::ios::binary).write(reinterpret_cast<const char*>(bytes.data()), bytes.size());
}

// A minimal ICC header (size, 'acsp' signature): enough for readers that carry it as bytes.
static Exiv2::DataBuf fake_icc() {
  Exiv2::DataBuf icc(132);
  std::fill(icc.pData_, icc.pData_ + icc.size_, 0);
  icc.pData_[3] = 132;
  std::copy_n("acsp", 4, icc.pData_ + 36);
  std::copy_n("emotune-test", 12, icc.pData_ + 100);
  return icc;
}

static void tag(const std::string& file, int orientation, bool with_icc) {
  auto image = Exiv2::ImageFactory::open(file);
  image->readMetadata();
  Exiv2::ExifData& exif = image->exifData();
  exif["Exif.Image.Orientation"] = uint16_t(orientation);
  exif["Exif.Image.Artist"] = "Emotune fixture";
  exif["Exif.Photo.UserComment"] = "charset=Ascii carried through edits";
  image->xmpData()["Xmp.dc.title"] = "Emotune fixture";
  image->xmpData()["Xmp.tiff.Orientation"] = std::to_string(orientation);
  if (with_icc) {
    Exiv2::DataBuf icc = fake_icc();
    image->setIccProfile(icc);
  }
  image->writeMetadata();
}

int main(int argc, char** argv) {
  const std::string dir = argc > 1 ? argv[1] : ".";
  Exiv2::XmpParser::initialize();
  // 24x16, asymmetric: a red block top-left, a blue block bottom-right, a grey gradient.
  cv::Mat pattern(16, 24, CV_8UC3);
  for (int y = 0; y < 16; ++y)
    for (int x = 0; x < 24; ++x) pattern.at<cv::Vec3b>(y, x) = cv::Vec3b(x * 10, y * 15, 128);
  pattern(cv::Rect(0, 0, 8, 6)).setTo(cv::Scalar(0, 0, 255));
  pattern(cv::Rect(18, 12, 6, 4)).setTo(cv::Scalar(255, 0, 0));
  cv::imwrite(dir + "/pattern.png", pattern);

  cv::Mat stored6, stored8;
  cv::rotate(pattern, stored6, cv::ROTATE_90_COUNTERCLOCKWISE);  // orientation 6 turns it back
  cv::rotate(pattern, stored8, cv::ROTATE_90_CLOCKWISE);         // orientation 8 turns it back
  cv::imwrite(dir + "/rotated_6.jpg", stored6, {cv::IMWRITE_JPEG_QUALITY, 100});
  tag(dir + "/rotated_6.jpg", 6, true);
  cv::imwrite(dir + "/rotated_8.tif", stored8);
  tag(dir + "/rotated_8.tif", 8, false);

  cv::Mat grey;
  cv::cvtColor(pattern, grey, cv::COLOR_BGR2GRAY);
  cv::imwrite(dir + "/grey.png", grey);
  cv::imwrite(dir + "/grey.jpg", grey);

  cv::Mat rgba16(16, 24, CV_16UC4);
  for (int y = 0; y < 16; ++y)
    for (int x = 0; x < 24; ++x)
      rgba16.at<cv::Vec4w>(y, x) = cv::Vec4w(x * 2731, y * 4000 + 7, 40000 + x * y, 65535 - x * 2000);
  cv::imwrite(dir + "/rgba16.png", rgba16);
  cv::Mat bgra;
  cv::cvtColor(pattern, bgra, cv::COLOR_BGR2BGRA);
  bgra(cv::Rect(12, 0, 12, 16)).forEach<cv::Vec4b>([](cv::Vec4b& p, const int*) { p[3] = 100; });
  cv::imwrite(dir + "/alpha.webp", bgra, {cv::IMWRITE_WEBP_QUALITY, 101});

  std::vector<unsigned char> jpeg;
  cv::imencode(".jpg", cv::Mat(64, 64, CV_8UC3, cv::Scalar(30, 90, 200)), jpeg);
  save_bytes(dir + "/truncated.jpg", std::vector<unsigned char>(jpeg.begin(), jpeg.begin() + jpeg.size() * 6 / 10));
  std::vector<unsigned char> png;
  cv::imencode(".png", pattern, png);
  std::vector<unsigned char> corrupt(png.begin(), png.begin() + 41);  // signature + IHDR + ...
  for (int i = 0; i < 200; ++i) corrupt.push_back(static_cast<unsigned char>(i * 37));
  save_bytes(dir + "/corrupt.png", corrupt);
  // A valid PNG header claiming 100000 x 100000 pixels (10 gigapixels), and nothing else.
  std::vector<unsigned char> huge(png.begin(), png.begin() + 33);
  const unsigned char wh[8] = {0x00, 0x01, 0x86, 0xA0, 0x00, 0x01, 0x86, 0xA0};
  std::copy(wh, wh + 8, huge.begin() + 16);
  save_bytes(dir + "/huge.png", huge);
  save_bytes(dir + "/empty.jpg", {});
  const std::string text = "this is a text file, not a photo\n";
  save_bytes(dir + "/not_an_image.jpg", std::vector<unsigned char>(text.begin(), text.end()));
  return 0;
}
