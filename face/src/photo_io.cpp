#include "emotune/face/photo_io.h"

#include <algorithm>
#include <cstring>
#include <mutex>
#include <optional>

#include <opencv2/imgproc.hpp>

#include "photo_codecs.h"

// exiv2 0.27's headers use std::auto_ptr, deprecated in C++17 but still present.
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wdeprecated-declarations"
#include <exiv2/exiv2.hpp>
#include <exiv2/webpimage.hpp>

namespace emotune {
namespace fs = std::filesystem;

namespace {

std::string quoted(const std::string& name) { return "'" + name + "'"; }

[[noreturn]] void fail(const std::string& name, const std::string& problem) {
  throw PhotoError(quoted(name) + ": " + problem);
}

std::string lower_extension(const fs::path& file) {
  std::string ext = file.extension().string();
  std::transform(ext.begin(), ext.end(), ext.begin(),
                 [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  return ext;
}

// exiv2's XMP toolkit must be initialised once before threads use it; its warnings on
// odd metadata would only clutter the output (problems surface as exceptions). On crafted
// files exiv2 throws std::overflow_error and other standard exceptions besides its own
// Exiv2::AnyError, so every call into it catches std::exception.
void init_exiv2() {
  static std::once_flag once;
  std::call_once(once, [] {
    Exiv2::XmpParser::initialize();
    Exiv2::LogMsg::setLevel(Exiv2::LogMsg::mute);
  });
}

bool is_supported_type(int type) {
  return type == Exiv2::ImageType::jpeg || type == Exiv2::ImageType::png ||
         type == Exiv2::ImageType::tiff || type == Exiv2::ImageType::webp;
}

bool is_jpeg_extension(const std::string& ext) { return ext == ".jpg" || ext == ".jpeg"; }

// Turns stored pixels upright for EXIF orientation 1-8 (as in the TIFF/EXIF standard).
cv::Mat apply_orientation(const cv::Mat& stored, int orientation) {
  cv::Mat upright;
  switch (orientation) {
    case 2: cv::flip(stored, upright, 1); break;
    case 3: cv::rotate(stored, upright, cv::ROTATE_180); break;
    case 4: cv::flip(stored, upright, 0); break;
    case 5: cv::transpose(stored, upright); break;
    case 6: cv::rotate(stored, upright, cv::ROTATE_90_CLOCKWISE); break;
    case 7: cv::transpose(stored, upright); cv::flip(upright, upright, -1); break;
    case 8: cv::rotate(stored, upright, cv::ROTATE_90_COUNTERCLOCKWISE); break;
    default: upright = stored; break;
  }
  return upright;
}

// The inverse of apply_orientation: upright pixels back to how orientation `orientation`
// stores them (6 and 8 are each other's inverse; the others are their own).
cv::Mat stored_orientation(const cv::Mat& upright, int orientation) {
  return apply_orientation(upright, orientation == 6 ? 8 : orientation == 8 ? 6 : orientation);
}

// Tags that describe the stored pixels of the source file rather than the picture; a
// carried copy would contradict the written file.
void drop_stale_exif(Exiv2::ExifData& exif) {
  static const char* const kImageStructure[] = {
      "Exif.Image.ImageWidth",       "Exif.Image.ImageLength",     "Exif.Image.BitsPerSample",
      "Exif.Image.Compression",      "Exif.Image.PhotometricInterpretation",
      "Exif.Image.StripOffsets",     "Exif.Image.SamplesPerPixel", "Exif.Image.RowsPerStrip",
      "Exif.Image.StripByteCounts",  "Exif.Image.PlanarConfiguration",
      "Exif.Image.TileWidth",        "Exif.Image.TileLength",      "Exif.Image.TileOffsets",
      "Exif.Image.TileByteCounts",   "Exif.Image.SampleFormat",    "Exif.Image.ExtraSamples",
      "Exif.Image.InterColorProfile"};
  for (const char* key : kImageStructure) {
    auto it = exif.findKey(Exiv2::ExifKey(key));
    if (it != exif.end()) exif.erase(it);
  }
  Exiv2::ExifThumb(exif).erase();
  auto orientation = exif.findKey(Exiv2::ExifKey("Exif.Image.Orientation"));
  if (orientation != exif.end()) exif["Exif.Image.Orientation"] = uint16_t(1);
}

PhotoMetadata carried_metadata(Exiv2::Image& image) {
  PhotoMetadata metadata;
  Exiv2::ExifData exif = image.exifData();
  if (!exif.empty()) {
    drop_stale_exif(exif);
    Exiv2::Blob blob;
    Exiv2::ExifParser::encode(blob, Exiv2::littleEndian, exif);
    metadata.exif.assign(blob.begin(), blob.end());
  }
  Exiv2::XmpData xmp = image.xmpData();
  if (!xmp.empty()) {
    auto orientation = xmp.findKey(Exiv2::XmpKey("Xmp.tiff.Orientation"));
    if (orientation != xmp.end()) xmp["Xmp.tiff.Orientation"] = "1";
    Exiv2::XmpParser::encode(metadata.xmp, xmp, Exiv2::XmpParser::useCompactFormat);
  }
  if (image.iccProfileDefined()) {
    const Exiv2::DataBuf* icc = image.iccProfile();
    metadata.icc.assign(icc->pData_, icc->pData_ + icc->size_);
  }
  return metadata;
}

int exif_orientation(Exiv2::Image& image) {
  const Exiv2::ExifData& exif = image.exifData();
  auto it = exif.findKey(Exiv2::ExifKey("Exif.Image.Orientation"));
  if (it == exif.end() || it->count() == 0) return 1;
  const long value = it->toLong();
  return value >= 1 && value <= 8 ? static_cast<int>(value) : 1;
}

// The pixels as the target format can hold them (see the header for the rules).
cv::Mat pixels_for_format(const cv::Mat& pixels, const std::string& ext) {
  const bool eight_bit_only = is_jpeg_extension(ext) || ext == ".webp";
  cv::Mat out = pixels;
  if (eight_bit_only && out.depth() == CV_16U) out.convertTo(out, CV_8U, 1.0 / 257.0);
  if (is_jpeg_extension(ext) && out.channels() == 4) {
    // Composite on white: JPEG has no alpha, and black behind transparency looks broken.
    cv::Mat bgr, alpha, blended, white(out.size(), CV_8UC3, cv::Scalar::all(255));
    cv::cvtColor(out, bgr, cv::COLOR_BGRA2BGR);
    cv::extractChannel(out, alpha, 3);
    alpha.convertTo(alpha, CV_32F, 1.0 / 255.0);
    cv::blendLinear(bgr, white, alpha, 1.0 - alpha, blended);
    out = blended;
  }
  return out;
}

// exiv2 0.27 writes a WebP's ICC profile under the chunk id "VP8X" instead of "ICCP", so
// no reader finds it: rename that chunk and set the ICC flag of the real VP8X header.
void fix_exiv2_webp_icc(std::vector<unsigned char>& webp, std::size_t icc_size) {
  std::size_t vp8x_flags = 0;
  for (std::size_t i = 12; i + 8 <= webp.size();) {
    const std::size_t length = webp[i + 4] | (webp[i + 5] << 8) | (webp[i + 6] << 16) |
                               (static_cast<std::size_t>(webp[i + 7]) << 24);
    if (std::equal(webp.begin() + i, webp.begin() + i + 4, "VP8X")) {
      if (vp8x_flags == 0) {
        vp8x_flags = i + 8;
      } else if (length == icc_size) {
        std::copy_n("ICCP", 4, webp.begin() + i);
        webp[vp8x_flags] |= 0x20;
      }
    }
    i += 8 + length + (length & 1);
  }
}

// exiv2 0.27 writes a PNG's iCCP chunk with an empty profile name, which the PNG standard
// forbids (libpng and ImageMagick reject it): give it the name "ICC profile".
void fix_exiv2_png_icc(std::vector<unsigned char>& png) {
  // CRC-32 of the PNG standard (bitwise; OpenCV and exiv2 do not expose theirs).
  auto crc32 = [](const unsigned char* data, std::size_t size) {
    std::uint32_t crc = 0xFFFFFFFFu;
    for (std::size_t i = 0; i < size; ++i) {
      crc ^= data[i];
      for (int k = 0; k < 8; ++k) crc = (crc >> 1) ^ (0xEDB88320u & (0u - (crc & 1u)));
    }
    return crc ^ 0xFFFFFFFFu;
  };
  auto be32 = [&](std::size_t at) {
    return (std::uint32_t(png[at]) << 24) | (std::uint32_t(png[at + 1]) << 16) | (std::uint32_t(png[at + 2]) << 8) |
           std::uint32_t(png[at + 3]);
  };
  auto put_be32 = [&](std::size_t at, std::uint32_t v) {
    for (int k = 0; k < 4; ++k) png[at + k] = static_cast<unsigned char>(v >> (24 - 8 * k));
  };
  for (std::size_t i = 8; i + 12 <= png.size();) {
    const std::uint32_t length = be32(i);
    if (std::equal(png.begin() + i + 4, png.begin() + i + 8, "iCCP") && length > 0 && png[i + 8] == 0) {
      static const std::string kName = "ICC profile";
      png.insert(png.begin() + static_cast<std::ptrdiff_t>(i + 8), kName.begin(), kName.end());
      put_be32(i, length + static_cast<std::uint32_t>(kName.size()));
      put_be32(i + 8 + length + kName.size(), crc32(png.data() + i + 4, 4 + length + kName.size()));
      return;
    }
    i += 12 + length;
  }
}

// Embeds `metadata` in `encoded`, whose stored pixels are `size` and shown by EXIF
// orientation `orientation` (1 unless a JPEG keeps its source's coding).
void embed_metadata(std::vector<unsigned char>& encoded, const PhotoMetadata& metadata,
                    cv::Size size, const std::string& name, int orientation) {
  init_exiv2();
  try {
    auto image = Exiv2::ImageFactory::open(encoded.data(), static_cast<long>(encoded.size()));
    image->readMetadata();
    if (!metadata.exif.empty() || orientation != 1) {
      Exiv2::ExifData exif;
      if (!metadata.exif.empty())
        Exiv2::ExifParser::decode(exif, metadata.exif.data(), static_cast<uint32_t>(metadata.exif.size()));
      if (exif.findKey(Exiv2::ExifKey("Exif.Photo.PixelXDimension")) != exif.end()) {
        exif["Exif.Photo.PixelXDimension"] = static_cast<uint32_t>(size.width);
        exif["Exif.Photo.PixelYDimension"] = static_cast<uint32_t>(size.height);
      }
      if (orientation != 1) exif["Exif.Image.Orientation"] = static_cast<uint16_t>(orientation);
      image->setExifData(exif);
    }
    if (!metadata.xmp.empty() && orientation != 1) {
      Exiv2::XmpData xmp;
      if (Exiv2::XmpParser::decode(xmp, metadata.xmp) == 0 &&
          xmp.findKey(Exiv2::XmpKey("Xmp.tiff.Orientation")) != xmp.end()) {
        xmp["Xmp.tiff.Orientation"] = std::to_string(orientation);
        image->setXmpData(xmp);
      } else {
        image->setXmpPacket(metadata.xmp);
      }
    } else if (!metadata.xmp.empty()) {
      image->setXmpPacket(metadata.xmp);
    }
    if (!metadata.icc.empty()) {
      Exiv2::DataBuf icc(metadata.icc.data(), static_cast<long>(metadata.icc.size()));
      image->setIccProfile(icc, false);
    }
    image->writeMetadata();
    Exiv2::BasicIo& io = image->io();
    io.seek(0, Exiv2::BasicIo::beg);
    Exiv2::DataBuf all = io.read(static_cast<long>(io.size()));
    encoded.assign(all.pData_, all.pData_ + all.size_);
    if (image->imageType() == Exiv2::ImageType::webp && !metadata.icc.empty())
      fix_exiv2_webp_icc(encoded, metadata.icc.size());
    if (image->imageType() == Exiv2::ImageType::png && !metadata.icc.empty()) fix_exiv2_png_icc(encoded);
  } catch (const std::exception& e) {
    fail(name, std::string("cannot embed the metadata: ") + e.what());
  }
}

// `pixels` (photo's, as JPEG holds them) as photo.jpeg_source with only the changed MCUs
// encoded again, in the source's stored orientation; nullopt when there is no source or
// it does not fit (another size or channel count, a colour space libjpeg cannot encode).
std::optional<std::vector<unsigned char>> with_jpeg_source_coding(const Photo& photo, const cv::Mat& pixels) {
  if (!photo.jpeg_source) return std::nullopt;
  const cv::Mat edited = stored_orientation(pixels, photo.original_orientation);
  const cv::Mat& original = photo.jpeg_source->stored_pixels;
  if (original.size() != edited.size() || original.type() != edited.type()) return std::nullopt;
  return codec::rewrite_changed_jpeg_blocks(photo.jpeg_source->bytes, original, edited);
}

}  // namespace

namespace codec {
void check_pixel_limit(std::int64_t width, std::int64_t height, std::int64_t max_pixels, const char* format) {
  if (width * height > max_pixels)
    throw CodecError((*format ? std::string(format) + " " : std::string()) + "image of " + std::to_string(width) + "x" + std::to_string(height) +
                     " pixels is larger than the limit of " + std::to_string(max_pixels) +
                     " pixels; refused before decoding");
}
}  // namespace codec

bool is_photo_extension(const fs::path& file) {
  const std::string ext = lower_extension(file);
  return is_jpeg_extension(ext) || ext == ".png" || ext == ".tif" || ext == ".tiff" || ext == ".webp";
}

Photo decode_photo(const std::vector<unsigned char>& bytes, const std::string& name,
                   const PhotoReadSettings& settings) {
  if (bytes.empty()) fail(name, "empty file");
  init_exiv2();
  Exiv2::Image::AutoPtr image;
  try {
    image = Exiv2::ImageFactory::open(bytes.data(), static_cast<long>(bytes.size()));
  } catch (const std::exception&) {
    fail(name, "not an image in a supported format (JPEG, PNG, TIFF, WebP)");
  }
  if (!image.get() || !is_supported_type(image->imageType()))
    fail(name, "not an image in a supported format (JPEG, PNG, TIFF, WebP)");
  bool metadata_ok = true;
  int orientation = 1;
  try {
    image->readMetadata();
    orientation = exif_orientation(*image);
  } catch (const std::exception&) {
    metadata_ok = false;  // unreadable metadata: the pixels may still decode
  }
  // exiv2 knows the size even when later metadata fails to parse (0 when unknown; each
  // decoder checks its own header too).
  try {
    codec::check_pixel_limit(image->pixelWidth(), image->pixelHeight(), settings.max_pixels, "");
  } catch (const codec::CodecError& e) {
    fail(name, e.what());
  }

  Photo photo;
  const codec::DecodeRequest request{settings.max_pixels, settings.grey, &photo.warnings};
  cv::Mat stored;
  try {
    switch (image->imageType()) {
      case Exiv2::ImageType::jpeg: stored = codec::decode_jpeg(bytes, request); break;
      case Exiv2::ImageType::png: stored = codec::decode_png(bytes, request); break;
      case Exiv2::ImageType::tiff: stored = codec::decode_tiff(bytes, request); break;
      default: stored = codec::decode_webp(bytes, request); break;
    }
  } catch (const codec::CodecError& e) {
    fail(name, e.what());
  }
  photo.original_orientation = orientation;
  photo.pixels = apply_orientation(stored, photo.original_orientation);
  // A copy, not a view of `pixels`: a caller editing the pixels in place must not change
  // what the edit is compared with (a copy costs far less than decoding again).
  if (image->imageType() == Exiv2::ImageType::jpeg && !settings.grey)
    photo.jpeg_source = std::make_shared<const JpegSource>(JpegSource{bytes, stored.clone()});
  if (metadata_ok) {
    try {
      photo.metadata = carried_metadata(*image);
    } catch (const std::exception&) {
      photo.metadata = {};  // metadata that cannot be re-encoded is dropped, not fatal
    }
  }
  return photo;
}

Photo read_photo(const fs::path& file, const PhotoReadSettings& settings) {
  std::vector<unsigned char> bytes;
  try {
    bytes = read_input_file(file);  // refuses folders, pipes and devices before opening
  } catch (const FileError& e) {
    throw PhotoError(e.what());
  }
  return decode_photo(bytes, file.string(), settings);
}

std::vector<unsigned char> encode_photo(const Photo& photo, const std::string& extension,
                                        const PhotoWriteSettings& settings) {
  const std::string ext = lower_extension(fs::path("x" + extension));
  if (!is_photo_extension("x" + ext))
    throw PhotoError("unsupported output format '" + extension + "' (use .jpg, .png, .tif or .webp)");
  if (photo.pixels.empty()) throw PhotoError("cannot encode an empty image");
  const cv::Mat pixels = pixels_for_format(photo.pixels, ext);
  std::vector<unsigned char> encoded;
  cv::Size stored_size = pixels.size();
  int orientation = 1;
  try {
    std::optional<std::vector<unsigned char>> kept;
    if (is_jpeg_extension(ext) && settings.jpeg_quality == 0) kept = with_jpeg_source_coding(photo, pixels);
    if (kept) {
      encoded = std::move(*kept);
      orientation = photo.original_orientation;
      if (orientation >= 5) stored_size = cv::Size(pixels.rows, pixels.cols);
    } else if (is_jpeg_extension(ext)) {
      encoded = codec::encode_jpeg(pixels, settings.jpeg_quality == 0 ? 95 : settings.jpeg_quality);
    } else if (ext == ".png") {
      encoded = codec::encode_png(pixels, settings.png_compression);
    } else if (ext == ".webp") {
      encoded = codec::encode_webp(pixels, settings.webp_quality);
    } else {
      encoded = codec::encode_tiff(pixels);
    }
  } catch (const codec::CodecError& e) {
    throw PhotoError(e.what());
  }
  if (!photo.metadata.empty() || orientation != 1)
    embed_metadata(encoded, photo.metadata, stored_size, "encoded " + ext, orientation);
  return encoded;
}

void write_photo(const fs::path& file, const Photo& photo, const PhotoWriteSettings& settings) {
  if (!is_photo_extension(file))
    fail(file.string(), "unsupported output format (use .jpg, .png, .tif or .webp)");
  std::vector<unsigned char> bytes;
  try {
    bytes = encode_photo(photo, file.extension().string(), settings);
  } catch (const PhotoError& e) {
    fail(file.string(), e.what());
  }
  try {
    write_file_atomically(file, bytes, settings.overwrite);
  } catch (const FileError& e) {
    throw PhotoError(e.what());  // one error type for every photo problem
  }
}

}  // namespace emotune

#pragma GCC diagnostic pop
