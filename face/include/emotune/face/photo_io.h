#pragma once
// Reading and writing photos: JPEG (libjpeg-turbo), PNG (libpng), TIFF (libtiff) and WebP
// (libwebp), with the pixels upright (EXIF orientation applied) and the EXIF, XMP and ICC
// metadata carried to the output (exiv2).
//
// Pixels keep their depth and channels: 8- or 16-bit, grey (1 channel), BGR (3) or
// BGRA (4), in OpenCV's channel order. Formats that cannot hold what the pixels are get
// the nearest they can: JPEG and WebP store 8 bits (16-bit values are scaled by 1/257),
// JPEG drops alpha (composited on white). PNG and TIFF keep everything.
//
// A photo read from a JPEG and written to a JPEG keeps the input's coding: only the MCUs
// (8x8 to 16x16 pixel blocks) whose pixels changed are encoded again, every other block's
// DCT coefficients are copied, and the EXIF orientation tag is kept (docs/editing.md
// "JPEG outputs"). A JPEG quality asks for a full encode instead.
//
// Nothing is printed: damaged data is a PhotoError, and the decoders' other warnings are
// returned in Photo::warnings.
//
// Thread safety: every function here may be called from several threads at once.
#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <memory>
#include <stdexcept>
#include <string>
#include <vector>

#include <opencv2/core.hpp>

#include "emotune/core/safe_file.h"  // write_file_atomically, the rule every output follows

namespace emotune {

// Thrown for any unreadable or unwritable photo; what() names the file and the problem.
class PhotoError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// Metadata carried from an input to an output, as raw blocks. The EXIF orientation tag is
// already 1 (the pixels are upright) and the EXIF thumbnail is dropped (it would show the
// unedited photo).
struct PhotoMetadata {
  std::vector<unsigned char> exif;  // TIFF-structured EXIF block (APP1 body without "Exif\0\0")
  std::string xmp;                  // XMP packet
  std::vector<unsigned char> icc;   // ICC colour profile
  bool empty() const { return exif.empty() && xmp.empty() && icc.empty(); }
};

struct JpegSource;

// A value: a copy shares the pixels (cv::Mat) and the JPEG source, and copies the metadata.
struct Photo {
  cv::Mat pixels;  // upright; CV_8U or CV_16U; 1, 3 or 4 channels
  PhotoMetadata metadata;
  int original_orientation = 1;  // the EXIF orientation (1-8) that was applied on reading
  // The decoder's non-fatal warnings, each "FORMAT: message" (without the file name).
  std::vector<std::string> warnings;
  // The JPEG file the pixels were decoded from (null for other formats): encode_photo to
  // JPEG re-encodes only the blocks where `pixels` differ from its decoding.
  std::shared_ptr<const JpegSource> jpeg_source;
};

// A JPEG file and its pixels as decoded and stored (before the EXIF orientation), in a
// buffer of their own: what a JPEG output's changed blocks are found against.
struct JpegSource {
  std::vector<unsigned char> bytes;
  cv::Mat stored_pixels;
};

struct PhotoReadSettings {
  // Photos with more pixels than this are refused from their header, before any pixel
  // buffer is allocated (default 200 megapixels, about 0.6 GB as 8-bit BGR).
  std::int64_t max_pixels = 200'000'000;
  // Decode to 8-bit grey, as the landmark detector reads photos: a JPEG's own luma, a
  // PNG's through libpng (0.299 R + 0.587 G + 0.114 B), others through cv::cvtColor.
  bool grey = false;
};

struct PhotoWriteSettings {
  // 1-100: a full JPEG encode at that quality (4:2:0 chroma). 0: a photo read from a JPEG
  // keeps that JPEG's coding (only changed blocks re-encoded); any other photo is encoded
  // at quality 95.
  int jpeg_quality = 0;
  int webp_quality = 95;  // 1-100; above 100 means lossless
  int png_compression = 3;  // 0-9: zlib level (3 is much faster than 9 and rarely much larger)
  bool overwrite = false;  // replace an existing file; otherwise an existing file is an error
};

// True for the extensions read_photo/write_photo handle (.jpg .jpeg .png .tif .tiff .webp,
// any letter case).
bool is_photo_extension(const std::filesystem::path& file);

// Reads and decodes `file`, applies its EXIF orientation and keeps its metadata.
// Throws PhotoError naming the file for: missing or empty file, a folder, a pipe, device
// or socket (refused before opening: see read_input_file), unknown format, a header
// claiming more than settings.max_pixels, corrupt or truncated data ("'x.jpg': corrupt
// JPEG data (<the decoder's message>)"), including what libjpeg only warns about.
Photo read_photo(const std::filesystem::path& file, const PhotoReadSettings& settings = {});

// As read_photo, from the bytes of a file; `name` is used in error messages only (and
// names the file in PhotoError).
Photo decode_photo(const std::vector<unsigned char>& bytes, const std::string& name,
                   const PhotoReadSettings& settings = {});

// Encodes `photo` in the format its extension `extension` (".png", ".jpg", ...) names,
// embedding its metadata. To JPEG with settings.jpeg_quality 0 and a photo.jpeg_source of
// the pixels' size and channels: the source's coding with only the changed MCUs encoded
// again, stored in the source's orientation with its orientation tag (the upright pixels
// are flipped/transposed back exactly). Throws PhotoError.
std::vector<unsigned char> encode_photo(const Photo& photo, const std::string& extension,
                                        const PhotoWriteSettings& settings = {});

// Encodes `photo` for the extension of `file` and writes it to a temporary file beside
// `file`, then renames it into place: `file` is never seen half written, and nothing is
// left behind on failure. Throws PhotoError naming `file` for: a missing or non-folder
// parent, an existing `file` without settings.overwrite, any write error (disk full, ...).
void write_photo(const std::filesystem::path& file, const Photo& photo,
                 const PhotoWriteSettings& settings = {});

}  // namespace emotune
