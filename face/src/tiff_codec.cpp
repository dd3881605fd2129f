// TIFF decoding and encoding with libtiff on memory, nothing printed (photo_codecs.h).
#include <tiffio.h>

#include <algorithm>
#include <cstdarg>
#include <cstdio>
#include <cstring>
#include <memory>

#include <opencv2/imgproc.hpp>

#include "photo_codecs.h"

namespace emotune::codec {

namespace {

// A TIFF file in memory: read from `in`, or written to `out`.
struct TiffFile {
  const Bytes* in = nullptr;
  Bytes* out = nullptr;
  std::uint64_t position = 0;
  std::string problem;  // libtiff's first error
  std::vector<std::string>* warnings = nullptr;

  std::uint64_t size() const { return in ? in->size() : out->size(); }
};

TiffFile& file_of(thandle_t handle) { return *static_cast<TiffFile*>(handle); }

tmsize_t read_proc(thandle_t handle, void* data, tmsize_t length) {
  TiffFile& f = file_of(handle);
  if (!f.in || length < 0 || f.position >= f.in->size()) return 0;
  const std::uint64_t n = std::min<std::uint64_t>(static_cast<std::uint64_t>(length), f.in->size() - f.position);
  std::memcpy(data, f.in->data() + f.position, n);
  f.position += n;
  return static_cast<tmsize_t>(n);
}

tmsize_t write_proc(thandle_t handle, void* data, tmsize_t length) {
  TiffFile& f = file_of(handle);
  if (!f.out || length < 0) return -1;
  const std::uint64_t end = f.position + static_cast<std::uint64_t>(length);
  if (end > f.out->size()) f.out->resize(end);
  std::memcpy(f.out->data() + f.position, data, static_cast<std::size_t>(length));
  f.position = end;
  return length;
}

toff_t seek_proc(thandle_t handle, toff_t offset, int whence) {
  TiffFile& f = file_of(handle);
  const std::uint64_t base = whence == SEEK_SET ? 0 : whence == SEEK_CUR ? f.position : f.size();
  f.position = base + offset;
  return f.position;
}

int close_proc(thandle_t) { return 0; }
toff_t size_proc(thandle_t handle) { return file_of(handle).size(); }

std::string formatted(const char* module, const char* format, va_list args) {
  char text[512];
  std::vsnprintf(text, sizeof text, format, args);
  return module && *module ? std::string(module) + ": " + text : std::string(text);
}

int on_error(TIFF*, void* user, const char* module, const char* format, va_list args) {
  TiffFile& f = *static_cast<TiffFile*>(user);
  if (f.problem.empty()) f.problem = formatted(module, format, args);
  return 1;  // handled: libtiff's global handler (stderr) is not called
}

int on_warning(TIFF*, void* user, const char* module, const char* format, va_list args) {
  TiffFile& f = *static_cast<TiffFile*>(user);
  if (!f.warnings) return 1;
  const std::string text = "TIFF: " + formatted(module, format, args);
  if (std::find(f.warnings->begin(), f.warnings->end(), text) == f.warnings->end()) f.warnings->push_back(text);
  return 1;
}

struct TiffCloser {
  void operator()(TIFF* tiff) const { TIFFClose(tiff); }
};
using TiffHandle = std::unique_ptr<TIFF, TiffCloser>;

TiffHandle open_tiff(TiffFile& file, const char* mode) {
  TIFFOpenOptions* options = TIFFOpenOptionsAlloc();
  TIFFOpenOptionsSetErrorHandlerExtR(options, on_error, &file);
  TIFFOpenOptionsSetWarningHandlerExtR(options, on_warning, &file);
  // "m": no memory mapping (the procs below read the buffer).
  TiffHandle tiff(TIFFClientOpenExt("photo", mode, &file, read_proc, write_proc, seek_proc, close_proc, size_proc,
                                    nullptr, nullptr, options));
  TIFFOpenOptionsFree(options);
  return tiff;
}

[[noreturn]] void corrupt(const TiffFile& file, const char* what) {
  throw CodecError("corrupt TIFF data (" + (file.problem.empty() ? std::string(what) : file.problem) + ")");
}

// Samples straight from the strips or tiles, for 8/16-bit unsigned contiguous grey/RGB(A).
cv::Mat read_samples(TIFF* tiff, const TiffFile& file, int width, int height, int channels, int depth) {
  cv::Mat samples(height, width, CV_MAKETYPE(depth, channels));
  if (TIFFIsTiled(tiff)) {
    std::uint32_t tile_w = 0, tile_h = 0;
    TIFFGetField(tiff, TIFFTAG_TILEWIDTH, &tile_w);
    TIFFGetField(tiff, TIFFTAG_TILELENGTH, &tile_h);
    if (tile_w == 0 || tile_h == 0) corrupt(file, "tile size 0");
    cv::Mat tile(static_cast<int>(tile_h), static_cast<int>(tile_w), samples.type());
    for (std::uint32_t y = 0; y < static_cast<std::uint32_t>(height); y += tile_h)
      for (std::uint32_t x = 0; x < static_cast<std::uint32_t>(width); x += tile_w) {
        if (TIFFReadTile(tiff, tile.data, x, y, 0, 0) < 0) corrupt(file, "unreadable tile");
        const cv::Rect part(static_cast<int>(x), static_cast<int>(y),
                            std::min<int>(static_cast<int>(tile_w), width - static_cast<int>(x)),
                            std::min<int>(static_cast<int>(tile_h), height - static_cast<int>(y)));
        tile(cv::Rect(0, 0, part.width, part.height)).copyTo(samples(part));
      }
  } else {
    for (int y = 0; y < height; ++y)
      if (TIFFReadScanline(tiff, samples.ptr(y), static_cast<std::uint32_t>(y), 0) < 0)
        corrupt(file, "unreadable strip");
  }
  return samples;
}

}  // namespace

cv::Mat decode_tiff(const Bytes& bytes, const DecodeRequest& request) {
  TiffFile file;
  file.in = &bytes;
  file.warnings = request.warnings;
  TiffHandle tiff = open_tiff(file, "rm");
  if (!tiff) corrupt(file, "unreadable header");
  std::uint32_t width = 0, height = 0;
  std::uint16_t bits = 1, samples_per_pixel = 1, photometric = PHOTOMETRIC_MINISBLACK, planar = PLANARCONFIG_CONTIG,
                format = SAMPLEFORMAT_UINT;
  TIFFGetField(tiff.get(), TIFFTAG_IMAGEWIDTH, &width);
  TIFFGetField(tiff.get(), TIFFTAG_IMAGELENGTH, &height);
  TIFFGetFieldDefaulted(tiff.get(), TIFFTAG_BITSPERSAMPLE, &bits);
  TIFFGetFieldDefaulted(tiff.get(), TIFFTAG_SAMPLESPERPIXEL, &samples_per_pixel);
  TIFFGetFieldDefaulted(tiff.get(), TIFFTAG_PLANARCONFIG, &planar);
  TIFFGetFieldDefaulted(tiff.get(), TIFFTAG_SAMPLEFORMAT, &format);
  TIFFGetField(tiff.get(), TIFFTAG_PHOTOMETRIC, &photometric);
  if (width == 0 || height == 0) corrupt(file, "no image size");
  check_pixel_limit(width, height, request.max_pixels, "TIFF");
  const int w = static_cast<int>(width), h = static_cast<int>(height);

  const bool plain = (bits == 8 || bits == 16) && format == SAMPLEFORMAT_UINT && planar == PLANARCONFIG_CONTIG &&
                     ((photometric == PHOTOMETRIC_MINISBLACK && samples_per_pixel <= 2) ||
                      (photometric == PHOTOMETRIC_RGB && (samples_per_pixel == 3 || samples_per_pixel == 4)));
  cv::Mat pixels;
  if (plain) {
    const cv::Mat samples = read_samples(tiff.get(), file, w, h, samples_per_pixel, bits == 16 ? CV_16U : CV_8U);
    switch (samples_per_pixel) {
      case 1: pixels = samples; break;
      case 2: {  // grey and alpha -> BGRA
        pixels.create(h, w, CV_MAKETYPE(samples.depth(), 4));
        const int from_to[] = {0, 0, 0, 1, 0, 2, 1, 3};
        cv::mixChannels(&samples, 1, &pixels, 1, from_to, 4);
        break;
      }
      case 3: cv::cvtColor(samples, pixels, cv::COLOR_RGB2BGR); break;
      default: cv::cvtColor(samples, pixels, cv::COLOR_RGBA2BGRA); break;
    }
  } else {
    // Anything else, 8-bit RGBA. Asking for the file's own orientation keeps the rows as
    // stored (photo_io applies the orientation).
    std::uint16_t orientation = ORIENTATION_TOPLEFT;
    TIFFGetFieldDefaulted(tiff.get(), TIFFTAG_ORIENTATION, &orientation);
    cv::Mat rgba(h, w, CV_8UC4);
    if (!TIFFReadRGBAImageOriented(tiff.get(), width, height, reinterpret_cast<std::uint32_t*>(rgba.data),
                                   orientation, 0))
      corrupt(file, "unsupported or unreadable layout");
    cv::cvtColor(rgba, pixels, samples_per_pixel == 2 || samples_per_pixel == 4 ? cv::COLOR_RGBA2BGRA
                                                                                : cv::COLOR_RGBA2BGR);
  }
  if (!file.problem.empty()) corrupt(file, "");
  if (!request.grey) return pixels;
  cv::Mat grey = pixels;
  if (grey.depth() == CV_16U) grey.convertTo(grey, CV_8U, 1.0 / 257.0);
  if (grey.channels() != 1) cv::cvtColor(grey, grey, grey.channels() == 4 ? cv::COLOR_BGRA2GRAY : cv::COLOR_BGR2GRAY);
  return grey;
}

Bytes encode_tiff(const cv::Mat& pixels) {
  CV_Assert((pixels.depth() == CV_8U || pixels.depth() == CV_16U) &&
            (pixels.channels() == 1 || pixels.channels() == 3 || pixels.channels() == 4));
  Bytes out;
  TiffFile file;
  file.out = &out;
  {
    TiffHandle tiff = open_tiff(file, "w");
    if (!tiff) throw CodecError("cannot encode as TIFF: " + file.problem);
    const int channels = pixels.channels();
    TIFF* t = tiff.get();
    TIFFSetField(t, TIFFTAG_IMAGEWIDTH, static_cast<std::uint32_t>(pixels.cols));
    TIFFSetField(t, TIFFTAG_IMAGELENGTH, static_cast<std::uint32_t>(pixels.rows));
    TIFFSetField(t, TIFFTAG_BITSPERSAMPLE, static_cast<std::uint16_t>(pixels.depth() == CV_16U ? 16 : 8));
    TIFFSetField(t, TIFFTAG_SAMPLESPERPIXEL, static_cast<std::uint16_t>(channels));
    TIFFSetField(t, TIFFTAG_PHOTOMETRIC, channels == 1 ? PHOTOMETRIC_MINISBLACK : PHOTOMETRIC_RGB);
    TIFFSetField(t, TIFFTAG_PLANARCONFIG, PLANARCONFIG_CONTIG);
    TIFFSetField(t, TIFFTAG_COMPRESSION, COMPRESSION_LZW);
    TIFFSetField(t, TIFFTAG_PREDICTOR, PREDICTOR_HORIZONTAL);
    if (channels == 4) {
      const std::uint16_t extra[] = {EXTRASAMPLE_UNASSALPHA};
      TIFFSetField(t, TIFFTAG_EXTRASAMPLES, 1, extra);
    }
    TIFFSetField(t, TIFFTAG_ROWSPERSTRIP, TIFFDefaultStripSize(t, 0));
    cv::Mat row;
    for (int y = 0; y < pixels.rows; ++y) {
      const cv::Mat in = pixels.row(y);
      if (channels == 1)
        row = in.clone();
      else
        cv::cvtColor(in, row, channels == 3 ? cv::COLOR_BGR2RGB : cv::COLOR_BGRA2RGBA);
      if (TIFFWriteScanline(t, row.data, static_cast<std::uint32_t>(y), 0) < 0)
        throw CodecError("cannot encode as TIFF: " + file.problem);
    }
    if (!TIFFWriteDirectory(t)) throw CodecError("cannot encode as TIFF: " + file.problem);
  }
  return out;
}

}  // namespace emotune::codec
