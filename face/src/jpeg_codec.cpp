// JPEG decoding and full encoding with libjpeg-turbo; its messages (jpeg_messages.h).
#include <algorithm>
#include <cstdio>
#include <cstdlib>

#include <jerror.h>
#include <opencv2/imgproc.hpp>

#include "jpeg_messages.h"
#include "photo_codecs.h"

namespace emotune::codec {

namespace {

std::string message_of(j_common_ptr cinfo) {
  char text[JMSG_LENGTH_MAX];
  (*cinfo->err->format_message)(cinfo, text);
  return text;
}

JpegMessages& owner(j_common_ptr cinfo) { return *reinterpret_cast<JpegMessages::Link*>(cinfo->err)->owner; }

// libjpeg only warns for these and fills what it could not decode with grey (the
// arithmetic decoder's "Corrupt JPEG data: bad arithmetic code" is found by its text: its
// code is not declared in every libjpeg build).
bool means_damaged_data(int code, const std::string& text) {
  if (code != JWRN_BOGUS_ICC && text.rfind("Corrupt JPEG data", 0) == 0) return true;
  switch (code) {
    case JWRN_BOGUS_PROGRESSION:
    case JWRN_EXTRANEOUS_DATA:
    case JWRN_HIT_MARKER:
    case JWRN_HUFF_BAD_CODE:
    case JWRN_JPEG_EOF:
    case JWRN_MUST_RESYNC:
    case JWRN_NOT_SEQUENTIAL:
    case JWRN_TOO_MUCH_DATA:
      return true;
    default:
      return false;
  }
}

// The jumps below leave no C++ object alive in the frames they skip (longjmp runs no
// destructors): the message is stored first, in a function that has returned.
void on_error(j_common_ptr cinfo) {
  owner(cinfo).problem = "corrupt JPEG data (" + message_of(cinfo) + ")";
  std::longjmp(owner(cinfo).jump, 1);
}

// Keeps a warning, or the problem when it means damaged data (then true).
bool is_damage_kept(j_common_ptr cinfo) {
  const int code = cinfo->err->msg_code;
  const std::string message = message_of(cinfo);
  JpegMessages& m = owner(cinfo);
  if (code == JWRN_JPEG_EOF) {
    m.problem = "truncated JPEG data (" + message + ")";
    return true;
  }
  if (means_damaged_data(code, message)) {
    m.problem = "corrupt JPEG data (" + message + ")";
    return true;
  }
  if (!m.warnings) return false;
  const std::string text = "JPEG: " + message;
  for (const std::string& w : *m.warnings)
    if (w == text) return false;
  m.warnings->push_back(text);
  return false;
}

void on_message(j_common_ptr cinfo, int level) {
  if (level >= 0) return;  // trace messages
  if (is_damage_kept(cinfo)) std::longjmp(owner(cinfo).jump, 1);
}

// Adobe's CMYK JPEGs store inverted ink (255 = none): BGR = ink * key / 255.
cv::Mat bgr_from_inverted_cmyk(const cv::Mat& cmyk) {
  cv::Mat bgr(cmyk.size(), CV_8UC3);
  for (int y = 0; y < cmyk.rows; ++y) {
    const unsigned char* in = cmyk.ptr(y);
    unsigned char* out = bgr.ptr(y);
    for (int x = 0; x < cmyk.cols; ++x, in += 4, out += 3) {
      const int k = in[3];
      out[0] = static_cast<unsigned char>((in[2] * k + 127) / 255);
      out[1] = static_cast<unsigned char>((in[1] * k + 127) / 255);
      out[2] = static_cast<unsigned char>((in[0] * k + 127) / 255);
    }
  }
  return bgr;
}

}  // namespace

jpeg_error_mgr* JpegMessages::install() {
  jpeg_std_error(&link.manager);
  link.manager.error_exit = on_error;
  link.manager.emit_message = on_message;
  link.owner = this;
  return &link.manager;
}

cv::Mat decode_jpeg(const Bytes& bytes, const DecodeRequest& request) {
  jpeg_decompress_struct cinfo;
  JpegMessages messages(request.warnings);
  cv::Mat pixels;
  bool inverted_cmyk = false;
  cinfo.err = messages.install();
  jpeg_create_decompress(&cinfo);
  if (setjmp(messages.jump)) {
    jpeg_destroy_decompress(&cinfo);
    throw CodecError(messages.problem);
  }
  jpeg_mem_src(&cinfo, bytes.data(), static_cast<unsigned long>(bytes.size()));
  jpeg_read_header(&cinfo, TRUE);
  if (static_cast<std::int64_t>(cinfo.image_width) * cinfo.image_height > request.max_pixels) {
    jpeg_destroy_decompress(&cinfo);
    check_pixel_limit(cinfo.image_width, cinfo.image_height, request.max_pixels, "JPEG");
  }
  if (cinfo.num_components == 4) {
    cinfo.out_color_space = JCS_CMYK;  // libjpeg turns YCCK into CMYK
    inverted_cmyk = true;
  } else if (cinfo.num_components == 1 || request.grey) {
    cinfo.out_color_space = JCS_GRAYSCALE;
  } else {
    cinfo.out_color_space = JCS_EXT_BGR;
  }
  jpeg_start_decompress(&cinfo);
  pixels.create(static_cast<int>(cinfo.output_height), static_cast<int>(cinfo.output_width),
                CV_8UC(cinfo.output_components));
  while (cinfo.output_scanline < cinfo.output_height) {
    JSAMPROW rows[16];
    const int n = std::min<int>(16, static_cast<int>(cinfo.output_height - cinfo.output_scanline));
    for (int i = 0; i < n; ++i) rows[i] = pixels.ptr(static_cast<int>(cinfo.output_scanline) + i);
    jpeg_read_scanlines(&cinfo, rows, static_cast<JDIMENSION>(n));
  }
  jpeg_finish_decompress(&cinfo);
  jpeg_destroy_decompress(&cinfo);
  if (!inverted_cmyk) return pixels;
  cv::Mat bgr = bgr_from_inverted_cmyk(pixels);
  if (!request.grey) return bgr;
  cv::Mat grey;
  cv::cvtColor(bgr, grey, cv::COLOR_BGR2GRAY);
  return grey;
}

Bytes encode_jpeg(const cv::Mat& pixels, int quality) {
  CV_Assert(pixels.depth() == CV_8U && (pixels.channels() == 1 || pixels.channels() == 3));
  jpeg_compress_struct cinfo;
  JpegMessages messages;
  unsigned char* buffer = nullptr;
  unsigned long size = 0;
  Bytes out;
  cinfo.err = messages.install();
  jpeg_create_compress(&cinfo);
  if (setjmp(messages.jump)) {
    jpeg_destroy_compress(&cinfo);
    std::free(buffer);
    throw CodecError("cannot encode as JPEG: " + messages.problem);
  }
  jpeg_mem_dest(&cinfo, &buffer, &size);
  cinfo.image_width = static_cast<JDIMENSION>(pixels.cols);
  cinfo.image_height = static_cast<JDIMENSION>(pixels.rows);
  cinfo.input_components = pixels.channels();
  cinfo.in_color_space = pixels.channels() == 1 ? JCS_GRAYSCALE : JCS_EXT_BGR;
  jpeg_set_defaults(&cinfo);
  jpeg_set_quality(&cinfo, std::clamp(quality, 1, 100), TRUE);
  jpeg_start_compress(&cinfo, TRUE);
  while (cinfo.next_scanline < cinfo.image_height) {
    JSAMPROW row = const_cast<JSAMPROW>(pixels.ptr(static_cast<int>(cinfo.next_scanline)));
    jpeg_write_scanlines(&cinfo, &row, 1);
  }
  jpeg_finish_compress(&cinfo);
  out.assign(buffer, buffer + size);
  jpeg_destroy_compress(&cinfo);
  std::free(buffer);
  return out;
}

}  // namespace emotune::codec
