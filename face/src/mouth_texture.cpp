#include "emotune/face/mouth_texture.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>

#include <opencv2/imgproc.hpp>
#include <opencv2/shape/shape_transformer.hpp>

#include "emotune/core/parallel.h"
#include "emotune/face/face_features.h"
#include "emotune/face/ibug68.h"
#include "emotune/face/mouth_appearance.h"

namespace emotune {
namespace {
// The nostrils, the outer lips and the inner lips without their corners.
constexpr std::array<int, kTexturePointCount> texture_landmarks() {
  std::array<int, kTexturePointCount> points{};
  std::size_t n = 0;
  for (int i = ibug68::kNostrils.first; i <= ibug68::kNostrils.last; ++i) points[n++] = i;
  for (int i = ibug68::kMouth.first; i <= ibug68::kMouth.last; ++i)
    if (ibug68::is_inner_point(i)) points[n++] = i;
  return points;
}
constexpr std::array<int, kTexturePointCount> kTextureLandmarks = texture_landmarks();
static_assert(kTextureLandmarks.back() == ibug68::kInnerLips.last, "every texture point filled in");
// Smoothing of the crop splines (OpenCV's regularization, crop pixels): the inner lips of
// a closed mouth coincide, which an exact spline cannot interpolate.
constexpr double kSplineRegularization = 1.0;

const cv::Size kCrop(kMouthPatchWidth, kMouthPatchHeight);

// The crop's corners and side midpoints, held in place by every crop spline.
std::vector<cv::Point2f> crop_anchors() {
  const float w = kMouthPatchWidth - 1.0f, h = kMouthPatchHeight - 1.0f;
  return {{0, 0}, {w / 2, 0}, {w, 0}, {0, h / 2}, {w, h / 2}, {0, h}, {w / 2, h}, {w, h}};
}

// For every crop pixel q, the thin-plate spline through from[i] -> to[i] (plus the fixed
// anchors) evaluated at q: a CV_32FC2 map for cv::remap. The spline is evaluated on a
// coarse grid (its nodes where cv::resize puts them) and upsampled bilinearly, as the
// photo warp does: it is smooth, and OpenCV's evaluation costs ~1 ms for every pixel.
cv::Mat crop_spline_map(std::vector<cv::Point2f> from, std::vector<cv::Point2f> to) {
  constexpr int kCols = 16, kRows = 11;
  for (const cv::Point2f& a : crop_anchors()) from.push_back(a), to.push_back(a);
  std::vector<cv::DMatch> matches(from.size());
  for (std::size_t i = 0; i < matches.size(); ++i) matches[i] = cv::DMatch(int(i), int(i), 0.f);
  auto tps = cv::createThinPlateSplineShapeTransformer(kSplineRegularization);
  tps->estimateTransformation(from, to, matches);  // applyTransformation then maps from -> to
  const float step_x = static_cast<float>(kCrop.width) / kCols, step_y = static_cast<float>(kCrop.height) / kRows;
  std::vector<cv::Point2f> nodes, mapped;
  for (int j = 0; j < kRows; ++j)
    for (int i = 0; i < kCols; ++i) nodes.emplace_back((i + 0.5f) * step_x - 0.5f, (j + 0.5f) * step_y - 0.5f);
  tps->applyTransformation(nodes, mapped);
  cv::Mat map;
  cv::resize(cv::Mat(mapped, true).reshape(2, kRows), map, kCrop, 0, 0, cv::INTER_LINEAR);
  return map;
}

cv::Point2d apply_affine(const cv::Matx23d& a, const cv::Point2d& p) {
  return {a(0, 0) * p.x + a(0, 1) * p.y + a(0, 2), a(1, 0) * p.x + a(1, 1) * p.y + a(1, 2)};
}

// What the change does between the moved inner lips, where it follows what each pixel shows.
// Teeth: brighter than the lower face's mean grey by 0.10 of the full range and less
// saturated than 0.25 ((max - min) / max); nothing darker than the mean - 0.05 or more
// saturated than 0.45 (lips, beard, skin, the cavity) is; smooth in between. Measured on
// the sheet's LFW faces: teeth 0.17-0.35, lips and skin 0.35-0.65.
constexpr float kTeethBrighter[2] = {-0.05f, 0.10f};
constexpr float kTeethSaturation[2] = {0.25f, 0.45f};
// The learnt darkening (nasolabial folds, mouth corners) of a happier change is applied
// this much more: it carries what the teeth brightening no longer does where there are no teeth.
constexpr float kHappierShading = 1.5f;
// The opening's edge is feathered over this many crop pixels (a Gaussian's sigma).
constexpr double kOpeningFeather = 1.0;

float smoothstep(const float (&edges)[2], float v) {
  const float t = std::clamp((v - edges[0]) / (edges[1] - edges[0]), 0.f, 1.f);
  return t * t * (3 - 2 * t);
}

// BT.601 luma weights (B, G, R order): what the detector's grey conversion reads.
constexpr float kLuma[3] = {0.114f, 0.587f, 0.299f};
// The grey of a pixel with `colours` channels (1: the value itself, 3 or more: its luma).
float grey_of(const float* px, int colours) {
  return colours < 3 ? px[0] : kLuma[0] * px[0] + kLuma[1] * px[1] + kLuma[2] * px[2];
}

// 0 on the crop's outermost pixels, rising as a raised cosine to 1 at `width` pixels in.
cv::Mat feather_window(int width) {
  cv::Mat w(kCrop, CV_32F);
  for (int y = 0; y < kCrop.height; ++y)
    for (int x = 0; x < kCrop.width; ++x) {
      const int inside = std::min({x, y, kCrop.width - 1 - x, kCrop.height - 1 - y});
      const double t = width > 0 ? std::min(1.0, static_cast<double>(inside) / width) : 1.0;
      w.at<float>(y, x) = static_cast<float>(0.5 - 0.5 * std::cos(M_PI * t));
    }
  return w;
}

// Where a smile fold runs, in eye distances: from just outside its nose wing, past its mouth
// corner this far out, to this far out and down; the band is this wide and feathered so, and
// a line in it at most this radius wide (chosen on the sample photo at D = -3, whose folds
// are 2-4 px wide at 47 px between the eyes; looked at on LFW smiles).
constexpr double kFoldWingOut = 0.05, kFoldCornerOut = 0.15, kFoldEndOut = 0.2, kFoldEndDown = 0.3;
constexpr double kFoldBandWidth = 0.25, kFoldFeather = 0.08, kFoldLineRadius = 0.06;
}  // namespace

void relax_smile_folds(cv::Mat& image, const Landmarks& landmarks, double amount, const cv::Rect& region) {
  if (!(amount > 0) || image.empty()) return;
  amount = std::min(amount, 1.0);
  const FaceFrame frame = face_frame(landmarks);
  const double eye = frame.scale;
  // Unit directions of the face: down it, and out of its right side (the image's left).
  const cv::Point2d down = frame.to_image({0, 1}) / eye, out_of_right = frame.to_image({-1, 0}) / eye;
  std::array<std::array<cv::Point2d, 3>, 2> folds;  // each a polyline
  // Each fold from the nostril's outer end (iBUG 31, 35) past its mouth corner.
  const std::array<std::pair<int, int>, 2> ends = {{{ibug68::kNostrils.first, ibug68::kRightMouthCorner},
                                                    {ibug68::kNostrils.last, ibug68::kLeftMouthCorner}}};
  std::vector<cv::Point2f> vertices;
  for (std::size_t k = 0; k < 2; ++k) {
    const cv::Point2d wing = landmarks[static_cast<std::size_t>(ends[k].first)];
    const cv::Point2d corner = landmarks[static_cast<std::size_t>(ends[k].second)];
    const cv::Point2d out = k == 0 ? out_of_right : -out_of_right;
    folds[k] = {wing + kFoldWingOut * eye * out, corner + kFoldCornerOut * eye * out,
                corner + eye * (kFoldEndOut * out + kFoldEndDown * down)};
    for (const cv::Point2d& p : folds[k]) vertices.emplace_back(p);
  }
  const cv::Rect bounds = cv::boundingRect(vertices);
  const int margin = cvCeil(eye * (kFoldBandWidth / 2 + 3 * kFoldFeather + kFoldLineRadius)) + 2;
  const cv::Rect window = cv::Rect(bounds.x - margin, bounds.y - margin, bounds.width + 2 * margin,
                                   bounds.height + 2 * margin) &
                          region & cv::Rect(cv::Point(), image.size());
  if (window.empty()) return;
  const cv::Point2d origin(window.x, window.y);

  cv::Mat band = cv::Mat::zeros(window.size(), CV_32F);
  const int thickness = std::max(1, static_cast<int>(std::lround(kFoldBandWidth * eye)));
  for (const auto& fold : folds)
    for (std::size_t i = 0; i + 1 < fold.size(); ++i)
      cv::line(band, fold[i] - origin, fold[i + 1] - origin, cv::Scalar(1.0), thickness, cv::LINE_AA);
  cv::GaussianBlur(band, band, cv::Size(), kFoldFeather * eye);
  // Never the lips: their edges are dark lines too.
  cv::Mat lips = cv::Mat::zeros(window.size(), CV_32F);
  std::vector<cv::Point> outer;
  for (int i = ibug68::kOuterLips.first; i <= ibug68::kOuterLips.last; ++i)
    outer.emplace_back(cv::Point2d(landmarks[static_cast<std::size_t>(i)]) - origin);
  cv::fillPoly(lips, std::vector<std::vector<cv::Point>>{outer}, cv::Scalar(1.0), cv::LINE_AA);
  cv::dilate(lips, lips, cv::Mat(), cv::Point(-1, -1), std::max(1, static_cast<int>(std::lround(0.03 * eye))));
  cv::GaussianBlur(lips, lips, cv::Size(), std::max(0.5, kFoldFeather * eye / 2));
  band = band.mul(1 - cv::min(lips, 1.0));

  const double full = image.depth() == CV_16U ? 65535.0 : image.depth() == CV_32F ? 1.0 : 255.0;
  const int colours = std::min(image.channels(), 3);
  cv::Mat target = image(window), pixels;
  target.convertTo(pixels, CV_MAKETYPE(CV_32F, image.channels()), 1.0 / full);
  cv::Mat grey(window.size(), CV_32F);
  for (int y = 0; y < pixels.rows; ++y) {
    const float* px = pixels.ptr<float>(y);
    float* g = grey.ptr<float>(y);
    for (int x = 0; x < pixels.cols; ++x, px += image.channels()) g[x] = grey_of(px, colours);
  }
  const int radius = std::max(1, static_cast<int>(std::lround(kFoldLineRadius * eye)));
  cv::Mat closed;
  cv::morphologyEx(grey, closed, cv::MORPH_CLOSE,
                   cv::getStructuringElement(cv::MORPH_ELLIPSE, cv::Size(2 * radius + 1, 2 * radius + 1)));
  const float a = static_cast<float>(amount);
  for (int y = 0; y < pixels.rows; ++y) {
    float* px = pixels.ptr<float>(y);
    const float *g = grey.ptr<float>(y), *c = closed.ptr<float>(y), *w = band.ptr<float>(y);
    for (int x = 0; x < pixels.cols; ++x, px += image.channels()) {
      const float lift = a * w[x] * std::max(0.f, c[x] - g[x]);
      for (int ch = 0; ch < colours; ++ch) px[ch] = std::min(1.f, px[ch] + lift);
    }
  }
  pixels.convertTo(target, image.type(), full);
}

std::vector<cv::Point2f> texture_points(const Landmarks& landmarks) {
  const cv::Matx23d to_crop = mouth_crop_transform(landmarks);
  std::vector<cv::Point2f> points;
  for (int i : kTextureLandmarks) points.push_back(apply_affine(to_crop, landmarks[static_cast<std::size_t>(i)]));
  return points;
}

cv::Mat shape_free_patch(const cv::Mat& patch, const Landmarks& landmarks, const std::vector<cv::Point2f>& mean_shape) {
  if (patch.type() != CV_8UC1 || patch.size() != kCrop)
    throw InvalidArgument("shape_free_patch: expected a 48 x 32 8-bit grey crop from mouth_patch");
  // Each mean-shape pixel samples the face's crop where the spline puts it.
  const cv::Mat map = crop_spline_map(mean_shape, texture_points(landmarks));
  cv::Mat grey, shape_free;
  patch.convertTo(grey, CV_32F);
  cv::remap(grey, shape_free, map, cv::noArray(), cv::INTER_LINEAR, cv::BORDER_REPLICATE);
  return shape_free;
}

double patch_contrast(const cv::Mat& patch) {
  cv::Scalar mean, deviation;
  cv::meanStdDev(patch, mean, deviation);
  return std::max(deviation[0], 1.0);
}

void MouthTexture::apply(cv::Mat& image, const Landmarks& landmarks, double strength_change, double contrast,
                         const cv::Rect& region) const {
  if (empty() || strength_change == 0.0) return;
  const cv::Matx23d to_crop = mouth_crop_transform(landmarks);
  // The change in this face's crop: each crop pixel reads the mean-shape pixel it came from;
  // beside it, how much each crop pixel lies between the moved inner lips (60-67).
  cv::Mat change_in_crop;
  cv::remap(change, change_in_crop, crop_spline_map(texture_points(landmarks), mean_shape), cv::noArray(),
            cv::INTER_LINEAR, cv::BORDER_CONSTANT, cv::Scalar(0));
  std::vector<cv::Point> inner_lips;  // in 1/16 crop pixels: fillPoly's 4 fractional bits
  for (int i = ibug68::kInnerLips.first; i <= ibug68::kInnerLips.last; ++i) {
    const cv::Point2d p = apply_affine(to_crop, landmarks[static_cast<std::size_t>(i)]) * 16.0;
    inner_lips.emplace_back(cvRound(p.x), cvRound(p.y));
  }
  cv::Mat opening = cv::Mat::zeros(kCrop, CV_32F);
  cv::fillPoly(opening, std::vector<std::vector<cv::Point>>{inner_lips}, cv::Scalar(1.0), cv::LINE_AA, 4);
  cv::GaussianBlur(opening, opening, cv::Size(), kOpeningFeather);
  cv::Mat in_crop;
  cv::merge(std::vector<cv::Mat>{change_in_crop, opening}, in_crop);
  // The image pixels the crop covers.
  cv::Matx23d to_image;
  cv::invertAffineTransform(to_crop, to_image);
  std::vector<cv::Point2f> corners;
  for (const cv::Point2d c : {cv::Point2d(0, 0), cv::Point2d(kCrop.width, 0), cv::Point2d(0, kCrop.height),
                              cv::Point2d(kCrop.width, kCrop.height)})
    corners.push_back(apply_affine(to_image, c));
  const cv::Rect window = cv::boundingRect(corners) & region & cv::Rect(cv::Point(), image.size());
  if (window.empty()) return;
  cv::Matx23d from_window = to_crop;  // window pixel -> crop pixel
  for (int r = 0; r < 2; ++r) from_window(r, 2) += to_crop(r, 0) * window.x + to_crop(r, 1) * window.y;
  cv::Mat delta;  // per window pixel: the change (in units of the full range) and the opening
  cv::warpAffine(in_crop, delta, from_window, window.size(), cv::INTER_LINEAR | cv::WARP_INVERSE_MAP,
                 cv::BORDER_CONSTANT, cv::Scalar(0, 0));
  const double scale = strength_change * contrast / 255.0;  // 255 grey levels in 8 bits
  const double full = image.depth() == CV_16U ? 65535.0 : image.depth() == CV_32F ? 1.0 : 255.0;
  const int colours = std::min(image.channels(), 3);  // a 4th (alpha) channel stays
  cv::Mat target = image(window), pixels;
  target.convertTo(pixels, CV_MAKETYPE(CV_32F, image.channels()), 1.0 / full);
  // Each value moves in the logistic domain, logit(u') = logit(u) + 4 d, that is
  // u' = u e / (1 - u + u e) with e = exp(4 d): the change is d at mid-grey (lips, skin)
  // and shrinks towards black and white, so an open mouth's dark cavity is not filled with
  // grey, teeth are not blown out to flat white, and the texture's detail stays.
  // In colour, the luma (BT.601, what the detector's grey conversion reads) changes as the
  // channels moved so would change it, and every channel changes by that same amount: the
  // chroma stays, so red lips become lighter or darker red instead of grey (moving each
  // channel on its own moved the darker channels most, which greyed them).
  const auto grey = [&](const float* px) { return grey_of(px, colours); };
  const cv::Scalar window_mean = cv::mean(pixels);
  const float mean_colour[3] = {static_cast<float>(window_mean[0]), static_cast<float>(window_mean[1]),
                                static_cast<float>(window_mean[2])};
  const float mean_grey = grey(mean_colour);
  const bool happier = strength_change > 0;
  for (int y = 0; y < pixels.rows; ++y) {
    float* row = pixels.ptr<float>(y);
    const float* d = delta.ptr<float>(y);
    for (int x = 0; x < pixels.cols; ++x) {
      float change_here = static_cast<float>(scale * d[2 * x]);
      if (change_here == 0.f) continue;
      float* px = row + x * image.channels();
      const bool brightens_teeth = d[2 * x] > 0;  // the learnt teeth lobe, whichever way D goes
      if (!brightens_teeth) {
        if (happier) change_here *= kHappierShading;
      } else if (const float open = d[2 * x + 1]; open > 0) {
        // A less happy mouth shows fewer teeth (the lips close over them), not darker ones;
        // a happier one brightens its teeth, not lips or beard a warp stretched into the
        // opening (they would turn into a flat pale patch).
        float saturation = 0;
        if (colours == 3) {
          const float most = std::max({px[0], px[1], px[2]}), least = std::min({px[0], px[1], px[2]});
          saturation = most > 0 ? (most - least) / most : 0.f;
        }
        const float teeth = (1 - smoothstep(kTeethSaturation, saturation)) * smoothstep(kTeethBrighter, grey(px) - mean_grey);
        const float kept = happier ? teeth : 1 - teeth;
        change_here *= 1 - open + open * kept;
      }
      const float e = std::exp(4.f * change_here);
      float u[3], moved[3];
      for (int c = 0; c < colours; ++c) {
        u[c] = std::clamp(px[c], 0.f, 1.f);
        moved[c] = u[c] * e / (1.f - u[c] + u[c] * e);
      }
      if (colours < 3) {
        std::copy(moved, moved + colours, px);
        continue;
      }
      const float shift = kLuma[0] * (moved[0] - u[0]) + kLuma[1] * (moved[1] - u[1]) + kLuma[2] * (moved[2] - u[2]);
      for (int c = 0; c < 3; ++c) px[c] = std::clamp(u[c] + shift, 0.f, 1.f);
    }
  }
  pixels.convertTo(target, image.depth(), full);  // rounds and saturates; unchanged where the change is 0
}

MouthTexture MouthTextureTrainer::train(const std::vector<cv::Mat>& patches, const std::vector<Landmarks>& landmarks,
                                        const std::vector<double>& strengths) const {
  const std::size_t n = patches.size();
  if (n < 2 || landmarks.size() != n || strengths.size() != n)
    throw InvalidArgument("MouthTextureTrainer: need >= 2 faces, each with a crop, landmarks and a strength");
  std::vector<std::vector<cv::Point2f>> points(n);
  parallel_for(n, jobs, [&](std::size_t i) { points[i] = texture_points(landmarks[i]); });
  MouthTexture t;
  t.mean_shape.assign(kTexturePointCount, cv::Point2f(0, 0));
  for (const auto& p : points)
    for (int k = 0; k < kTexturePointCount; ++k) t.mean_shape[static_cast<std::size_t>(k)] += p[static_cast<std::size_t>(k)];
  for (cv::Point2f& p : t.mean_shape) p /= static_cast<float>(n);

  // Standardized shape-free crops (the crop's own mean 0 and deviation 1: lighting and skin
  // tone are not what a smile changes).
  std::vector<cv::Mat> textures(n);
  parallel_for(n, jobs, [&](std::size_t i) {
    const cv::Mat shape_free = shape_free_patch(patches[i], landmarks[i], t.mean_shape);
    cv::Scalar mean, deviation;
    cv::meanStdDev(shape_free, mean, deviation);
    textures[i] = (shape_free - mean[0]) / std::max(deviation[0], 1.0);
  });
  double mean_strength = 0;
  for (double s : strengths) mean_strength += s / static_cast<double>(n);
  double spread = 0;
  cv::Mat covariance = cv::Mat::zeros(kCrop, CV_64F), texture64;
  for (std::size_t i = 0; i < n; ++i) {
    const double centred = strengths[i] - mean_strength;
    spread += centred * centred;
    textures[i].convertTo(texture64, CV_64F);
    covariance += centred * texture64;  // the texture mean drops out: sum of centred strengths is 0
  }
  if (!(spread > 0)) throw InvalidArgument("MouthTextureTrainer: the strengths are all equal");
  cv::Mat slope = covariance / spread;
  slope.convertTo(t.change, CV_32F);
  if (smoothing > 0) cv::GaussianBlur(t.change, t.change, cv::Size(), smoothing, smoothing, cv::BORDER_REPLICATE);
  t.change = t.change.mul(feather_window(feather));
  return t;
}

void write_mouth_texture(cv::FileStorage& fs, const std::string& key, const MouthTexture& t) {
  Matrix shape(kTexturePointCount, 2), change(kMouthPatchHeight, kMouthPatchWidth);
  for (int k = 0; k < kTexturePointCount; ++k)
    shape(k, 0) = t.mean_shape[static_cast<std::size_t>(k)].x, shape(k, 1) = t.mean_shape[static_cast<std::size_t>(k)].y;
  for (int y = 0; y < kMouthPatchHeight; ++y)
    for (int x = 0; x < kMouthPatchWidth; ++x) change(y, x) = t.change.at<float>(y, x);
  fs << key << "{";
  write_matrix(fs, "mean_shape", shape);
  write_matrix(fs, "change", change);
  fs << "}";
}

MouthTexture read_mouth_texture(const ModelReader& r) {
  const Matrix shape = r.matrix("mean_shape", kTexturePointCount, 2);
  const Matrix change = r.matrix("change", kMouthPatchHeight, kMouthPatchWidth);
  // Kept as floats: a double beyond their range would turn infinite.
  constexpr double kFloatMax = std::numeric_limits<float>::max();
  if ((shape.array().abs() > kFloatMax).any()) r.fail("mean_shape", "values beyond float range");
  if ((change.array().abs() > kFloatMax).any()) r.fail("change", "values beyond float range");
  MouthTexture t;
  for (int k = 0; k < kTexturePointCount; ++k)
    t.mean_shape.emplace_back(static_cast<float>(shape(k, 0)), static_cast<float>(shape(k, 1)));
  t.change.create(kCrop, CV_32F);
  for (int y = 0; y < kMouthPatchHeight; ++y)
    for (int x = 0; x < kMouthPatchWidth; ++x) t.change.at<float>(y, x) = static_cast<float>(change(y, x));
  return t;
}

}  // namespace emotune
