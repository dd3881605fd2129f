#include "emotune/face/edit_obstacle.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <vector>

#include <opencv2/imgproc.hpp>

#include "emotune/face/face_features.h"
#include "emotune/face/ibug68.h"
#include "emotune/face/lab_colour.h"

namespace emotune {

namespace {

cv::Point to_pixel(const cv::Point2f& p) { return {cvRound(p.x), cvRound(p.y)}; }

double median_of(std::vector<float> v) {
  std::nth_element(v.begin(), v.begin() + static_cast<std::ptrdiff_t>(v.size() / 2), v.end());
  return v[v.size() / 2];
}

}  // namespace

MouthCover mouth_cover(const cv::Mat& image, const Landmarks& l) {
  MouthCover cover;
  if (image.depth() != CV_8U || (image.channels() != 3 && image.channels() != 4)) return cover;
  const double eyes = face_frame(l).scale;
  // The face's neighbourhood only, in Lab.
  std::vector<cv::Point2f> points(l.begin(), l.end());
  const cv::Rect bounds(0, 0, image.cols, image.rows);
  const cv::Rect around = (cv::boundingRect(points) + cv::Size(2, 2)) & bounds;
  if (around.width < 4 || around.height < 4) return cover;
  cv::Mat bgr = image(around), lab;
  if (image.channels() == 4) cv::cvtColor(bgr, bgr, cv::COLOR_BGRA2BGR);
  lab = bgr_to_lab8(bgr);
  const cv::Point2f origin(static_cast<float>(around.x), static_cast<float>(around.y));
  const cv::Rect inside(0, 0, lab.cols, lab.rows);

  // Skin: small squares under each eye and between the brows.
  std::vector<float> skin_a, skin_b;
  const float half = static_cast<float>(0.07 * eyes);
  const cv::Point2f down = cv::Point2f(0, static_cast<float>(0.22 * eyes));
  const cv::Point2f up = cv::Point2f(0, static_cast<float>(-0.12 * eyes));
  using ibug68::kLeftLowerLid, ibug68::kRightLowerLid;
  for (const cv::Point2f& centre : {0.5f * (l[kRightLowerLid.first] + l[kRightLowerLid.last]) + down,
                                    0.5f * (l[kLeftLowerLid.first] + l[kLeftLowerLid.last]) + down,
                                    0.5f * (l[ibug68::kRightBrowInnerEnd] + l[ibug68::kLeftBrowInnerEnd]) + up}) {
    const cv::Point2f c = centre - origin;
    const cv::Rect square = cv::Rect(to_pixel(c - cv::Point2f(half, half)), to_pixel(c + cv::Point2f(half, half))) & inside;
    for (int y = square.y; y < square.br().y; ++y)
      for (int x = square.x; x < square.br().x; ++x) {
        const cv::Vec3b v = lab.at<cv::Vec3b>(y, x);
        skin_a.push_back(v[1]);
        skin_b.push_back(v[2]);
      }
  }
  if (skin_a.size() < 12) return cover;
  const double a0 = median_of(skin_a), b0 = median_of(skin_b);
  // OpenCV's 8-bit Lab puts neutral grey at a* = b* = 128; skin has a chroma of 10-30.
  constexpr double kLeastSkinChroma = 6.0;
  if (std::hypot(a0 - 128.0, b0 - 128.0) < kLeastSkinChroma) return cover;
  cover.colour = true;

  // The lips' polygon, and the mouth window: the lips' box grown by a fifth of the eye
  // distance on every side.
  std::vector<cv::Point> lips;
  for (int i = ibug68::kOuterLips.first; i <= ibug68::kOuterLips.last; ++i) lips.push_back(to_pixel(l[static_cast<std::size_t>(i)] - origin));
  cv::Mat lip_mask(lab.size(), CV_8U, cv::Scalar(0));
  cv::fillPoly(lip_mask, std::vector<std::vector<cv::Point>>{lips}, cv::Scalar(255));
  const int margin = static_cast<int>(std::lround(0.2 * eyes));
  const cv::Rect window = (cv::boundingRect(lips) + cv::Size(2 * margin, 2 * margin) - cv::Point(margin, margin)) & inside;
  if (window.empty()) return cover;

  // Redder than the skin (lips), by a*; foreign: far from the skin in a*b* other than by
  // being redder, e.g. bluer, yellower, or without colour.
  constexpr double kRedder = 4.0, kForeign = 12.0;
  const double skin_hue_a = (a0 - 128.0), skin_hue_b = (b0 - 128.0);
  const double skin_chroma = std::hypot(skin_hue_a, skin_hue_b);
  int window_count = 0, foreign = 0, lip_count = 0, red = 0, lip_foreign = 0;
  for (int y = window.y; y < window.br().y; ++y)
    for (int x = window.x; x < window.br().x; ++x) {
      const cv::Vec3b v = lab.at<cv::Vec3b>(y, x);
      const double da = v[1] - a0, db = v[2] - b0;
      // Lips differ from skin mostly along +a* (and some -b*); what is left of the
      // difference after that, or a loss of chroma, is foreign.
      const double redder = std::max(0.0, da);
      const double rest = std::hypot(da - redder, std::max(0.0, db));
      const double chroma = std::hypot(v[1] - 128.0, v[2] - 128.0);
      const bool is_foreign = rest > kForeign || chroma < 0.4 * skin_chroma;
      ++window_count;
      foreign += is_foreign;
      if (lip_mask.at<unsigned char>(y, x)) {
        ++lip_count;
        red += da > kRedder;
        lip_foreign += is_foreign;
      }
    }
  cv::Mat ring;
  cv::dilate(lip_mask, ring, cv::getStructuringElement(cv::MORPH_ELLIPSE, cv::Size(2 * margin + 1, 2 * margin + 1)));
  ring.setTo(0, lip_mask);
  std::vector<float> channels[2][3];  // [lips, ring][L, a, b]
  for (int y = window.y; y < window.br().y; ++y)
    for (int x = window.x; x < window.br().x; ++x) {
      const int which = lip_mask.at<unsigned char>(y, x) ? 0 : ring.at<unsigned char>(y, x) ? 1 : -1;
      if (which < 0) continue;
      const cv::Vec3b v = lab.at<cv::Vec3b>(y, x);
      for (int c = 0; c < 3; ++c) channels[which][c].push_back(v[c]);
    }
  if (!channels[0][0].empty() && !channels[1][0].empty()) {
    double sum = 0;
    for (int c = 0; c < 3; ++c) {
      const double d = (median_of(channels[0][c]) - median_of(channels[1][c])) * (c == 0 ? 0.5 : 1.0);
      sum += d * d;
    }
    cover.lip_contrast = std::sqrt(sum);
  }
  cover.foreign = window_count ? static_cast<double>(foreign) / window_count : 0.0;
  cover.lip_red = lip_count ? static_cast<double>(red) / lip_count : 0.0;
  cover.lip_foreign = lip_count ? static_cast<double>(lip_foreign) / lip_count : 0.0;
  return cover;
}

std::string edit_obstacle(const cv::Mat& image, const DetectedFace& face) {
  char reason[96];
  if (face.box.width < kMinEditableFaceWidth) {
    std::snprintf(reason, sizeof reason, "too small to edit (%d px wide, at least %d)", face.box.width,
                  kMinEditableFaceWidth);
    return reason;
  }
  const cv::Rect2f photo(0.f, 0.f, static_cast<float>(image.cols), static_cast<float>(image.rows));
  for (int i = ibug68::kBrowsToMouth.first; i <= ibug68::kBrowsToMouth.last; ++i)
    if (!photo.contains(face.landmarks[static_cast<std::size_t>(i)]))
      return "partial: part of the face is outside the photo";
  const MouthCover cover = mouth_cover(image, face.landmarks);
  if (!cover.colour) return {};
  // Chosen on 400 LFW faces with a flat patch and a microphone pasted over the mouth
  // (eval-detect) and checked on 400 others: a cover takes over the lips themselves, while
  // beards, stubble and dark or grey skin around the mouth leave the lips' own colour. A
  // foreign share of the window above 0.3 alone flagged 1.75 % of the uncovered faces;
  // with most of the lips foreign too, 0.25 %. Lips that are neither redder than the skin
  // nor stand out from the skin around them (a hand of the skin's colour) are not lips.
  constexpr double kMostForeign = 0.3, kMostLipForeign = 0.6, kLeastLipRed = 0.02, kLeastLipContrast = 2.0;
  if (cover.foreign > kMostForeign && cover.lip_foreign > kMostLipForeign) {
    std::snprintf(reason, sizeof reason, "mouth covered (foreign colour over %.0f %% of the lips)", 100.0 * cover.lip_foreign);
    return reason;
  }
  if (cover.lip_red < kLeastLipRed && cover.lip_contrast < kLeastLipContrast) return "mouth covered (no lips seen)";
  return {};
}

}  // namespace emotune
