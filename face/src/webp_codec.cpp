// WebP decoding and encoding with libwebp (photo_codecs.h).
#include <webp/decode.h>
#include <webp/encode.h>

#include <opencv2/imgproc.hpp>

#include "photo_codecs.h"

namespace emotune::codec {

cv::Mat decode_webp(const Bytes& bytes, const DecodeRequest& request) {
  WebPBitstreamFeatures features;
  const VP8StatusCode header = WebPGetFeatures(bytes.data(), bytes.size(), &features);
  if (header != VP8_STATUS_OK)
    throw CodecError("corrupt WebP data (header status " + std::to_string(static_cast<int>(header)) + ")");
  if (features.has_animation) throw CodecError("animated WebP is not supported");
  check_pixel_limit(features.width, features.height, request.max_pixels, "WebP");
  cv::Mat pixels(features.height, features.width, features.has_alpha ? CV_8UC4 : CV_8UC3);
  const std::size_t size = pixels.step * static_cast<std::size_t>(pixels.rows);
  const int stride = static_cast<int>(pixels.step);
  const bool ok = features.has_alpha ? WebPDecodeBGRAInto(bytes.data(), bytes.size(), pixels.data, size, stride)
                                     : WebPDecodeBGRInto(bytes.data(), bytes.size(), pixels.data, size, stride);
  if (!ok) throw CodecError("corrupt or truncated WebP data");
  if (!request.grey) return pixels;
  cv::Mat grey;
  cv::cvtColor(pixels, grey, features.has_alpha ? cv::COLOR_BGRA2GRAY : cv::COLOR_BGR2GRAY);
  return grey;
}

Bytes encode_webp(const cv::Mat& pixels, int quality) {
  CV_Assert(pixels.depth() == CV_8U);
  cv::Mat colour = pixels;
  if (colour.channels() == 1) cv::cvtColor(pixels, colour, cv::COLOR_GRAY2BGR);
  const bool alpha = colour.channels() == 4;
  const int stride = static_cast<int>(colour.step);
  std::uint8_t* encoded = nullptr;
  std::size_t size = 0;
  if (quality > 100)
    size = alpha ? WebPEncodeLosslessBGRA(colour.data, colour.cols, colour.rows, stride, &encoded)
                 : WebPEncodeLosslessBGR(colour.data, colour.cols, colour.rows, stride, &encoded);
  else
    size = alpha ? WebPEncodeBGRA(colour.data, colour.cols, colour.rows, stride, static_cast<float>(quality), &encoded)
                 : WebPEncodeBGR(colour.data, colour.cols, colour.rows, stride, static_cast<float>(quality), &encoded);
  if (size == 0) {
    WebPFree(encoded);
    throw CodecError("cannot encode as WebP (" + std::to_string(colour.cols) + "x" + std::to_string(colour.rows) +
                     " pixels; WebP holds at most 16383x16383)");
  }
  Bytes out(encoded, encoded + size);
  WebPFree(encoded);
  return out;
}

}  // namespace emotune::codec
