#pragma once
// CIE L*a*b* of 8-bit photos, as OpenCV's 8-bit COLOR_BGR2Lab encodes it, without its cost:
// OpenCV's first Lab conversion in a process builds large lookup tables in software
// floating point, which a one-photo `emotune edit` would pay for a few thousand pixels
// (see docs/BENCHMARKS.md).
#include <opencv2/core.hpp>

namespace emotune {

// requires: bgr is CV_8UC3 (blue, green, red; sRGB).
// ensures: returns a CV_8UC3 image of bgr's size holding, per pixel, L* * 255 / 100,
//   a* + 128 and b* + 128 rounded and saturated (D65 white, sRGB gamma removed first), the
//   encoding of cv::cvtColor(bgr, lab, cv::COLOR_BGR2Lab). This is the exact formula;
//   OpenCV interpolates tables, so its values differ slightly, most in dark colours (the
//   bounds on a grid of colours: LabColour.MatchesOpenCvsEightBitLabWithinOneLevel).
//   Views (non-continuous images) are read as they are; bgr is not changed.
// throws: InvalidArgument when bgr is not CV_8UC3.
// Thread safety: a pure function; safe from any thread.
cv::Mat bgr_to_lab8(const cv::Mat& bgr);

}  // namespace emotune
