#include "emotune/face/lab_colour.h"

#include <array>
#include <cmath>

#include "emotune/core/errors.h"

namespace emotune {

namespace {

// sRGB 0-255 to linear light 0-1.
const std::array<float, 256>& linear_light() {
  static const std::array<float, 256> table = [] {
    std::array<float, 256> t{};
    for (int i = 0; i < 256; ++i) {
      const double c = i / 255.0;
      t[static_cast<std::size_t>(i)] = static_cast<float>(c <= 0.04045 ? c / 12.92 : std::pow((c + 0.055) / 1.055, 2.4));
    }
    return t;
  }();
  return table;
}

float lab_f(float t) { return t > 0.008856f ? std::cbrt(t) : 7.787f * t + 16.0f / 116.0f; }

}  // namespace

cv::Mat bgr_to_lab8(const cv::Mat& bgr) {
  if (bgr.type() != CV_8UC3) throw InvalidArgument("bgr_to_lab8: expected an 8-bit BGR image");
  const auto& lin = linear_light();
  cv::Mat lab(bgr.size(), CV_8UC3);
  for (int y = 0; y < bgr.rows; ++y) {
    const cv::Vec3b* in = bgr.ptr<cv::Vec3b>(y);
    cv::Vec3b* out = lab.ptr<cv::Vec3b>(y);
    for (int x = 0; x < bgr.cols; ++x) {
      const float b = lin[in[x][0]], g = lin[in[x][1]], r = lin[in[x][2]];
      // sRGB primaries to XYZ, divided by the D65 white (0.950456, 1, 1.088754).
      const float fx = lab_f((0.412453f * r + 0.357580f * g + 0.180423f * b) / 0.950456f);
      const float y_lin = 0.212671f * r + 0.715160f * g + 0.072169f * b;
      const float fy = lab_f(y_lin);
      const float fz = lab_f((0.019334f * r + 0.119193f * g + 0.950227f * b) / 1.088754f);
      const float l_star = y_lin > 0.008856f ? 116.0f * fy - 16.0f : 903.3f * y_lin;
      out[x] = cv::Vec3b(cv::saturate_cast<uchar>(l_star * 255.0f / 100.0f),
                         cv::saturate_cast<uchar>(500.0f * (fx - fy) + 128.0f),
                         cv::saturate_cast<uchar>(200.0f * (fy - fz) + 128.0f));
    }
  }
  return lab;
}

}  // namespace emotune
