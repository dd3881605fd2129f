#pragma once
// CIE L*a*b* of 8-bit photos, as OpenCV's 8-bit COLOR_BGR2Lab encodes it, without its cost:
// OpenCV's first Lab conversion in a process builds about 5 MB of lookup tables in
// software floating point (about 100 ms of CPU), which a one-photo `emotune edit` would pay
// for a few thousand pixels.
#include <opencv2/core.hpp>

namespace emotune {

// requires: bgr is CV_8UC3 (blue, green, red; sRGB).
// ensures: returns a CV_8UC3 image of bgr's size holding, per pixel, L* * 255 / 100,
//   a* + 128 and b* + 128 rounded and saturated (D65 white, sRGB gamma removed first), the
//   encoding of cv::cvtColor(bgr, lab, cv::COLOR_BGR2Lab). This is the exact formula;
//   OpenCV interpolates tables, so its values differ by at most 1 for 99.9 % of colours
//   and by at most 3 (in dark colours) for any.
// throws: InvalidArgument when bgr is not CV_8UC3.
// Thread safety: a pure function; safe from any thread.
cv::Mat bgr_to_lab8(const cv::Mat& bgr);

}  // namespace emotune
