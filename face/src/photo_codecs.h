#pragma once
// The codecs behind photo_io (private to emotune_face): libjpeg-turbo, libpng, libtiff and
// libwebp on bytes in memory, in OpenCV's channel order (grey, BGR, BGRA).
//
// Every decoder reads the pixels as stored (no EXIF orientation applied), refuses a header
// of more than `max_pixels` pixels before allocating, and treats damaged data (what the
// library calls corrupt, a truncated file) as an error. None of them prints: errors become
// a CodecError whose what() is the problem without the file name ("corrupt JPEG data
// (...)"), and the library's non-fatal warnings are appended to `warnings`.
//
// Thread safety: every function may be called from several threads at once.
#include <cstdint>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

#include <opencv2/core.hpp>

namespace emotune::codec {

class CodecError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

using Bytes = std::vector<unsigned char>;

struct DecodeRequest {
  std::int64_t max_pixels = 0;         // > 0
  bool grey = false;                   // 8-bit grey out (JPEG: libjpeg's luma; PNG: libpng's)
  std::vector<std::string>* warnings;  // not null
};

// JPEG: 8-bit grey or BGR (CMYK converted to BGR).
cv::Mat decode_jpeg(const Bytes& bytes, const DecodeRequest& request);
// 8-bit grey or BGR at `quality` (1-100), libjpeg's defaults otherwise (4:2:0, baseline).
Bytes encode_jpeg(const cv::Mat& pixels, int quality);

// The JPEG `source` with the MCUs where `edited` differs from `original` re-encoded and
// every other MCU's DCT coefficients kept: `original` is decode_jpeg(source) and `edited`
// the same size and type, both as stored. Changed MCUs get libjpeg's forward DCT of the
// edited pixels, quantized with the source's tables. Sampling, quantization tables,
// progressive or baseline, arithmetic coding and the restart interval are the source's;
// Huffman tables are optimized. No markers are copied (metadata is embedded afterwards).
// std::nullopt when the source's colour space is not grey, YCbCr or RGB or its component
// count does not match `edited` (then a full encode is needed). `changed_mcus`, when
// given, receives the number of MCUs re-encoded.
std::optional<Bytes> rewrite_changed_jpeg_blocks(const Bytes& source, const cv::Mat& original,
                                                 const cv::Mat& edited, std::size_t* changed_mcus = nullptr);

// PNG: 8- or 16-bit grey, BGR or BGRA (palettes and low bit depths expanded, transparency
// becomes alpha, grey with alpha becomes BGRA).
cv::Mat decode_png(const Bytes& bytes, const DecodeRequest& request);
// zlib `level` 0-9 with the default strategy and libpng's adaptive filters.
Bytes encode_png(const cv::Mat& pixels, int level);

// TIFF: 8- and 16-bit grey/RGB(A) read as they are; other layouts (palette, YCbCr, CMYK,
// 1-bit, planar) through libtiff's RGBA reader as 8-bit BGRA.
cv::Mat decode_tiff(const Bytes& bytes, const DecodeRequest& request);
// LZW with the horizontal predictor.
Bytes encode_tiff(const cv::Mat& pixels);

// WebP: 8-bit BGR, or BGRA when the file has alpha. Animations are refused.
cv::Mat decode_webp(const Bytes& bytes, const DecodeRequest& request);
// 8-bit BGR or BGRA (grey is stored as BGR); quality above 100 means lossless.
Bytes encode_webp(const cv::Mat& pixels, int quality);

// Refuses width x height above max_pixels, naming the format ("JPEG", ...).
void check_pixel_limit(std::int64_t width, std::int64_t height, std::int64_t max_pixels, const char* format);

}  // namespace emotune::codec
