// PNG decoding and encoding with libpng, nothing printed (photo_codecs.h).
#include <png.h>
#include <zlib.h>

#include <algorithm>
#include <cstring>

#include "photo_codecs.h"

namespace emotune::codec {

namespace {

struct PngContext {
  const Bytes* in = nullptr;
  std::size_t position = 0;
  Bytes* out = nullptr;
  std::string problem;
  std::vector<std::string>* warnings = nullptr;
};

PngContext& context(png_structp png) { return *static_cast<PngContext*>(png_get_error_ptr(png)); }

void on_error(png_structp png, png_const_charp message) {
  context(png).problem = message;
  png_longjmp(png, 1);
}

void on_warning(png_structp png, png_const_charp message) {
  PngContext& c = context(png);
  if (!c.warnings) return;
  const std::string text = std::string("PNG: ") + message;
  if (std::find(c.warnings->begin(), c.warnings->end(), text) == c.warnings->end()) c.warnings->push_back(text);
}

void read_bytes(png_structp png, png_bytep data, png_size_t length) {
  PngContext& c = *static_cast<PngContext*>(png_get_io_ptr(png));
  if (length > c.in->size() - c.position) png_error(png, "file ends early");
  std::memcpy(data, c.in->data() + c.position, length);
  c.position += length;
}

void write_bytes(png_structp png, png_bytep data, png_size_t length) {
  PngContext& c = *static_cast<PngContext*>(png_get_io_ptr(png));
  c.out->insert(c.out->end(), data, data + length);
}

void flush_nothing(png_structp) {}

}  // namespace

cv::Mat decode_png(const Bytes& bytes, const DecodeRequest& request) {
  PngContext c;
  c.in = &bytes;
  c.warnings = request.warnings;
  png_structp png = png_create_read_struct(PNG_LIBPNG_VER_STRING, &c, on_error, on_warning);
  if (!png) throw CodecError("cannot decode PNG: out of memory");
  png_infop info = png_create_info_struct(png);
  cv::Mat pixels;
  std::vector<png_bytep> rows;
  bool too_large = false;
  png_uint_32 width = 0, height = 0;
  if (setjmp(png_jmpbuf(png))) {
    png_destroy_read_struct(&png, &info, nullptr);
    if (too_large) check_pixel_limit(width, height, request.max_pixels, "PNG");
    throw CodecError("corrupt PNG data (" + c.problem + ")");
  }
  if (!info) png_error(png, "out of memory");
  png_set_read_fn(png, &c, read_bytes);
  // The ICC profile is carried by exiv2, never applied here: libpng's check of it only warns
  // about profiles many cameras and editors embed (the sample photo's among them).
  png_set_option(png, PNG_SKIP_sRGB_CHECK_PROFILE, PNG_OPTION_ON);
  png_read_info(png, info);
  int bit_depth = 0, colour_type = 0;
  png_get_IHDR(png, info, &width, &height, &bit_depth, &colour_type, nullptr, nullptr, nullptr);
  if (static_cast<std::int64_t>(width) * height > request.max_pixels) {
    too_large = true;
    png_error(png, "too large");
  }
  // Palettes, grey below 8 bits and tRNS transparency become 8-bit samples and alpha.
  png_set_expand(png);
  if (request.grey) {
    png_set_strip_16(png);
    png_set_strip_alpha(png);
    if (colour_type & PNG_COLOR_MASK_COLOR) png_set_rgb_to_gray(png, 1, 0.299, 0.587);
  } else {
    if ((colour_type & PNG_COLOR_MASK_ALPHA) || png_get_valid(png, info, PNG_INFO_tRNS)) png_set_gray_to_rgb(png);
    png_set_bgr(png);
    if (bit_depth == 16) png_set_swap(png);  // little-endian samples, as cv::Mat holds them
  }
  png_set_interlace_handling(png);
  png_read_update_info(png, info);
  const int channels = png_get_channels(png, info);
  const int depth = png_get_bit_depth(png, info) == 16 ? CV_16U : CV_8U;
  pixels.create(static_cast<int>(height), static_cast<int>(width), CV_MAKETYPE(depth, channels));
  rows.resize(height);
  for (png_uint_32 y = 0; y < height; ++y) rows[y] = pixels.ptr(static_cast<int>(y));
  png_read_image(png, rows.data());
  png_read_end(png, nullptr);
  png_destroy_read_struct(&png, &info, nullptr);
  return pixels;
}

Bytes encode_png(const cv::Mat& pixels, int level) {
  CV_Assert((pixels.depth() == CV_8U || pixels.depth() == CV_16U) &&
            (pixels.channels() == 1 || pixels.channels() == 3 || pixels.channels() == 4));
  Bytes out;
  PngContext c;
  c.out = &out;
  png_structp png = png_create_write_struct(PNG_LIBPNG_VER_STRING, &c, on_error, on_warning);
  if (!png) throw CodecError("cannot encode as PNG: out of memory");
  png_infop info = png_create_info_struct(png);
  std::vector<png_bytep> rows;
  if (setjmp(png_jmpbuf(png))) {
    png_destroy_write_struct(&png, &info);
    throw CodecError("cannot encode as PNG: " + c.problem);
  }
  if (!info) png_error(png, "out of memory");
  png_set_write_fn(png, &c, write_bytes, flush_nothing);
  png_set_compression_level(png, std::clamp(level, 0, 9));
  png_set_compression_strategy(png, Z_DEFAULT_STRATEGY);
  const int channels = pixels.channels();
  png_set_IHDR(png, info, static_cast<png_uint_32>(pixels.cols), static_cast<png_uint_32>(pixels.rows),
               pixels.depth() == CV_16U ? 16 : 8,
               channels == 1 ? PNG_COLOR_TYPE_GRAY : channels == 3 ? PNG_COLOR_TYPE_RGB : PNG_COLOR_TYPE_RGBA,
               PNG_INTERLACE_NONE, PNG_COMPRESSION_TYPE_DEFAULT, PNG_FILTER_TYPE_DEFAULT);
  png_write_info(png, info);
  png_set_bgr(png);
  if (pixels.depth() == CV_16U) png_set_swap(png);
  rows.resize(static_cast<std::size_t>(pixels.rows));
  for (int y = 0; y < pixels.rows; ++y) rows[static_cast<std::size_t>(y)] = const_cast<png_bytep>(pixels.ptr(y));
  png_write_image(png, rows.data());
  png_write_end(png, info);
  png_destroy_write_struct(&png, &info);
  return out;
}

}  // namespace emotune::codec
