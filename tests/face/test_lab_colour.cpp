// bgr_to_lab8 against OpenCV's own 8-bit Lab conversion, whose encoding it promises.
#include <gtest/gtest.h>

#include <opencv2/imgproc.hpp>

#include "emotune/core/errors.h"
#include "emotune/face/lab_colour.h"

TEST(LabColour, MatchesOpenCvsEightBitLabWithinOneLevel) {
  // Every third level of each channel, and the ends: 86^3 colours.
  std::vector<int> levels;
  for (int v = 0; v < 255; v += 3) levels.push_back(v);
  levels.push_back(255);
  const int n = static_cast<int>(levels.size());
  cv::Mat bgr(n * n, n, CV_8UC3);
  for (int b = 0; b < n; ++b)
    for (int g = 0; g < n; ++g)
      for (int r = 0; r < n; ++r) bgr.at<cv::Vec3b>(b * n + g, r) = cv::Vec3b(levels[b], levels[g], levels[r]);
  cv::Mat ours = emotune::bgr_to_lab8(bgr), opencv;
  cv::cvtColor(bgr, opencv, cv::COLOR_BGR2Lab);
  cv::Mat difference;
  cv::absdiff(ours, opencv, difference);
  double worst = 0;
  cv::minMaxLoc(difference.reshape(1), nullptr, &worst);
  EXPECT_LE(worst, 3.0);  // OpenCV interpolates a table; the largest gaps are in dark colours
  const double values = static_cast<double>(difference.total()) * 3;
  EXPECT_GE(cv::countNonZero(difference.reshape(1) <= 1), 0.999 * values);
  // Most agree exactly: a systematic offset would show here before it reaches 1.
  EXPECT_GT(cv::countNonZero(difference.reshape(1) == 0), 0.85 * values);
}

TEST(LabColour, ViewsAndOtherTypes) {
  cv::Mat big(20, 30, CV_8UC3, cv::Scalar(40, 90, 200));
  const cv::Mat view = big(cv::Rect(3, 4, 10, 7));  // not continuous
  const cv::Mat lab = emotune::bgr_to_lab8(view);
  EXPECT_EQ(lab.size(), view.size());
  cv::Mat opencv;
  cv::cvtColor(view, opencv, cv::COLOR_BGR2Lab);
  EXPECT_LE(cv::norm(lab, opencv, cv::NORM_INF), 3.0);
  EXPECT_THROW(emotune::bgr_to_lab8(cv::Mat(4, 4, CV_8UC1)), emotune::InvalidArgument);
  EXPECT_THROW(emotune::bgr_to_lab8(cv::Mat(4, 4, CV_16UC3)), emotune::InvalidArgument);
}
