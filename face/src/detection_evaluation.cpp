#include "emotune/face/detection_evaluation.h"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <mutex>
#include <random>

#include <opencv2/imgproc.hpp>

#include "emotune/face/detector_pool.h"
#include "emotune/face/edit_obstacle.h"
#include "emotune/face/face_editor.h"
#include "emotune/face/face_features.h"
#include "emotune/face/ibug68.h"
#include "emotune/face/photo_io.h"

namespace emotune {

const char* to_string(Occluder occluder) {
  switch (occluder) {
    case Occluder::kPatch: return "patch";
    case Occluder::kMicrophone: return "microphone";
    case Occluder::kHand: return "hand";
  }
  return "patch";
}

namespace {

// Fingers of the face's own skin over the mouth corner on the image's left: the median
// colour under both eyes, 5 % darker, lit from above (15 % darker at the bottom), with
// a fine texture and a shadow along the edge towards the mouth, blended in over 1.5 px.
void lay_hand_over_corner(cv::Mat& image, const Landmarks& l, float eyes) {
  std::vector<cv::Vec3b> skin;
  for (const ibug68::Range lid : {ibug68::kRightLowerLid, ibug68::kLeftLowerLid}) {
    const cv::Point2f below = 0.5f * (l[static_cast<std::size_t>(lid.first)] + l[static_cast<std::size_t>(lid.last)]) +
                              cv::Point2f(0, 0.22f * eyes);
    const int half = std::max(1, cvRound(0.07 * eyes));
    const cv::Rect square = cv::Rect(cvRound(below.x) - half, cvRound(below.y) - half, 2 * half, 2 * half) &
                            cv::Rect(0, 0, image.cols, image.rows);
    for (int y = square.y; y < square.br().y; ++y)
      for (int x = square.x; x < square.br().x; ++x) skin.push_back(image.at<cv::Vec3b>(y, x));
  }
  if (skin.empty()) return;
  cv::Vec3f colour;
  for (int c = 0; c < 3; ++c) {
    std::vector<int> v;
    for (const cv::Vec3b& p : skin) v.push_back(p[c]);
    std::nth_element(v.begin(), v.begin() + static_cast<std::ptrdiff_t>(v.size() / 2), v.end());
    colour[c] = 0.95f * static_cast<float>(v[v.size() / 2]);
  }
  const cv::Point2f corner = l[ibug68::kRightMouthCorner], other = l[ibug68::kLeftMouthCorner];
  const cv::Point2f along = (other - corner) * (1.0f / static_cast<float>(cv::norm(other - corner)));
  // The fingertips reach a third of the way along the lips; the hand comes from outside.
  const cv::Point2f tip = corner + along * (0.34f * static_cast<float>(cv::norm(other - corner)));
  constexpr float kLength = 0.7f, kWidth = 0.3f;  // semi-axes, eye distances
  const cv::Point2f centre = tip - along * (kLength * eyes);
  const double angle = std::atan2(along.y, along.x) * 180.0 / CV_PI;
  // Drawn and blurred in a window around the fingers only, wider than the blurs reach.
  const cv::RotatedRect fingers(centre, cv::Size2f(2 * kLength * eyes, 2 * kWidth * eyes), static_cast<float>(angle));
  constexpr int kBlurReach = 8;
  const cv::Rect window = (fingers.boundingRect() + cv::Size(2 * kBlurReach, 2 * kBlurReach) -
                           cv::Point(kBlurReach, kBlurReach)) & cv::Rect(0, 0, image.cols, image.rows);
  if (window.empty()) return;
  const cv::RotatedRect in_window(centre - cv::Point2f(window.tl()), fingers.size, fingers.angle);
  cv::Mat mask = cv::Mat::zeros(window.size(), CV_32F), edge = cv::Mat::zeros(window.size(), CV_32F);
  cv::ellipse(mask, in_window, cv::Scalar(1.0), cv::FILLED, cv::LINE_AA);
  cv::ellipse(edge, in_window, cv::Scalar(1.0), std::max(1, cvRound(0.04 * eyes)), cv::LINE_AA);
  cv::GaussianBlur(mask, mask, cv::Size(), 1.5);
  cv::GaussianBlur(edge, edge, cv::Size(), 1.0);
  cv::RNG texture(0x68616e64);
  const cv::Rect around = cv::boundingRect(cv::Mat(mask > 0.01f)) + window.tl();
  const float top = centre.y - kWidth * eyes, height = 2 * kWidth * eyes;
  for (int y = around.y; y < around.br().y; ++y)
    for (int x = around.x; x < around.br().x; ++x) {
      const float m = mask.at<float>(y - window.y, x - window.x);
      if (m <= 0.f) continue;
      const float shade = (1.f - 0.15f * std::clamp((static_cast<float>(y) - top) / height, 0.f, 1.f)) *
                          (1.f - 0.3f * edge.at<float>(y - window.y, x - window.x)) *
                          (1.f + 0.03f * static_cast<float>(texture.gaussian(1.0)));
      cv::Vec3b& px = image.at<cv::Vec3b>(y, x);
      for (int c = 0; c < 3; ++c)
        px[c] = cv::saturate_cast<uchar>((1.f - m) * static_cast<float>(px[c]) + m * colour[c] * shade);
    }
}

}  // namespace

cv::Mat cover_mouth(const cv::Mat& photo, const Landmarks& l, Occluder occluder) {
  cv::Mat covered = photo.clone();
  const float eyes = static_cast<float>(face_frame(l).scale);
  cv::Point2f mouth(0, 0);
  constexpr ibug68::Range kLips = ibug68::kOuterLips;
  for (int i = kLips.first; i <= kLips.last; ++i) mouth += l[static_cast<std::size_t>(i)] * (1.0f / kLips.size());
  if (occluder == Occluder::kHand) {
    lay_hand_over_corner(covered, l, eyes);
  } else if (occluder == Occluder::kMicrophone) {
    cv::circle(covered, mouth + cv::Point2f(0, 0.15f * eyes), cvRound(0.4 * eyes), cv::Scalar(50, 50, 55), cv::FILLED);
  } else {
    const cv::Point2f half(0.8f * eyes, 0.4f * eyes);
    cv::rectangle(covered, cv::Rect(mouth - half, mouth + half), cv::Scalar(200, 160, 90), cv::FILLED);
  }
  return covered;
}

cv::Rect mouth_region(const Landmarks& l) {
  const std::vector<cv::Point2f> lips(l.begin() + 48, l.begin() + 60);
  const int margin = static_cast<int>(std::lround(0.25 * face_frame(l).scale));
  return cv::boundingRect(lips) + cv::Size(2 * margin, 2 * margin) - cv::Point(margin, margin);
}

double laplacian_variance(const cv::Mat& image, const cv::Rect& region) {
  const cv::Rect r = region & cv::Rect(0, 0, image.cols, image.rows);
  if (r.width < 3 || r.height < 3) return 0.0;
  cv::Mat grey = landmark_grey(detection_image(image(r).clone())), laplacian;
  cv::Laplacian(grey, laplacian, CV_64F);
  cv::Scalar mean, deviation;
  cv::meanStdDev(laplacian, mean, deviation);
  return deviation[0] * deviation[0];
}

namespace {

// The face of `faces` the photo is about: the one nearest the image centre.
const DetectedFace* central_face(const std::vector<DetectedFace>& faces, cv::Size size) {
  const DetectedFace* best = nullptr;
  double nearest = 1e300;
  for (const DetectedFace& f : faces) {
    const cv::Point2d c(f.box.x + 0.5 * f.box.width - 0.5 * size.width, f.box.y + 0.5 * f.box.height - 0.5 * size.height);
    if (c.dot(c) < nearest) nearest = c.dot(c), best = &f;
  }
  return best;
}

cv::Rect scaled(const cv::Rect& r, double s, cv::Point offset = {0, 0}) {
  return {cvRound(r.x * s) + offset.x, cvRound(r.y * s) + offset.y, cvRound(r.width * s), cvRound(r.height * s)};
}

// One photo's outcomes.
struct PhotoOutcome {
  bool measured = false;
  std::vector<bool> found_at_width;
  bool crop_found = false, skipped = false, covered[kOccluderCount] = {}, covered_skipped[kOccluderCount] = {};
  double sharpness = -1;  // < 0: not edited
};

PhotoOutcome evaluate_photo(const cv::Mat& photo, LandmarkDetector& detector, const std::shared_ptr<const FaceModel>& model,
                            const DetectionEvaluationSettings& s, std::mt19937_64& rng) {
  PhotoOutcome out;
  const std::vector<DetectedFace> faces = detector.detect(photo);
  const DetectedFace* face = central_face(faces, photo.size());
  if (!face) return out;
  out.measured = true;
  const cv::Rect box = face->box;
  // Shrunk onto a canvas three times its size, at a random place.
  for (int width : s.face_widths) {
    const double scale = static_cast<double>(width) / box.width;
    cv::Mat small;
    cv::resize(photo, small, cv::Size(), scale, scale, cv::INTER_AREA);
    cv::Mat canvas(small.rows * 3, small.cols * 3, CV_8UC3);
    cv::RNG noise(static_cast<std::uint64_t>(rng()));
    noise.fill(canvas, cv::RNG::UNIFORM, cv::Scalar::all(80), cv::Scalar::all(180));
    cv::GaussianBlur(canvas, canvas, cv::Size(0, 0), 3);
    const cv::Point at(static_cast<int>(rng() % static_cast<std::uint64_t>(canvas.cols - small.cols + 1)),
                       static_cast<int>(rng() % static_cast<std::uint64_t>(canvas.rows - small.rows + 1)));
    small.copyTo(canvas(cv::Rect(at, small.size())));
    out.found_at_width.push_back(overlapping_face(detector.detect(canvas), scaled(box, scale, at)) != nullptr);
  }
  // A tight square crop around the box, shown at an avatar's size.
  std::uniform_real_distribution<double> factor(s.crop_least, s.crop_most);
  std::uniform_int_distribution<int> side_px(s.crop_side_least, s.crop_side_most);
  const int side = cvRound(box.width * factor(rng)), shown = side_px(rng);
  const cv::Point centre = (box.tl() + box.br()) / 2;
  const cv::Rect crop = cv::Rect(centre.x - side / 2, centre.y - side / 2, side, side) & cv::Rect(cv::Point(), photo.size());
  cv::Mat avatar;
  cv::resize(photo(crop), avatar, cv::Size(shown, shown), 0, 0, shown < crop.width ? cv::INTER_AREA : cv::INTER_LINEAR);
  out.crop_found =
      overlapping_face(detector.detect(avatar), scaled(box - crop.tl(), static_cast<double>(shown) / crop.width)) != nullptr;
  // Skipped as it is, and covered.
  out.skipped = !edit_obstacle(photo, *face).empty();
  for (int k = 0; k < kOccluderCount; ++k) {
    const Occluder o = static_cast<Occluder>(k);
    const cv::Mat covered = cover_mouth(photo, face->landmarks, o);
    const std::vector<DetectedFace> again = detector.detect(covered);
    const DetectedFace* f = overlapping_face(again, box);
    out.covered[k] = f != nullptr;
    out.covered_skipped[k] = f && !edit_obstacle(covered, *f).empty();
  }
  // The sharpness of the edited region.
  if (model && !out.skipped) {
    Photo source;
    source.pixels = photo;
    const FaceEditor editor(source, model, {*face}, detector);
    const cv::Rect region = mouth_region(face->landmarks);
    const double before = laplacian_variance(photo, region);
    if (before > 0) out.sharpness = laplacian_variance(editor.render(s.delta), region) / before;
  }
  return out;
}

double quantile(std::vector<double> v, double q) {
  if (v.empty()) return 0.0;
  std::sort(v.begin(), v.end());
  return v[static_cast<std::size_t>(q * static_cast<double>(v.size() - 1))];
}

}  // namespace

DetectionEvaluation evaluate_detection(const std::string& images, const std::vector<std::string>& files,
                                       const LandmarkDetector& detector, std::shared_ptr<const FaceModel> model,
                                       const DetectionEvaluationSettings& settings, const ProgressCallback& progress) {
  const std::size_t n = std::min<std::size_t>(files.size(), static_cast<std::size_t>(std::max(settings.limit, 1)));
  std::vector<PhotoOutcome> outcomes(n);
  const int jobs = resolve_jobs(settings.jobs);
  DetectorPool pool(detector, jobs);
  parallel_for(
      n, jobs,
      [&](std::size_t k) {
        const std::string& file = files[k * files.size() / n];
        std::mt19937_64 rng(settings.seed * 1000003u + k);  // per photo: the same whatever the threads
        DetectorPool::Lease lease(pool);
        try {
          outcomes[k] = evaluate_photo(detection_image(read_photo(std::filesystem::path(images) / file).pixels),
                                       lease.detector(), model, settings, rng);
        } catch (const std::exception&) {
          outcomes[k] = PhotoOutcome{};  // unreadable: left out
        }
      },
      progress);
  DetectionEvaluation e;
  e.found_at_width.assign(settings.face_widths.size(), 0);
  std::vector<double> sharpness;
  for (const PhotoOutcome& o : outcomes) {
    if (!o.measured) continue;
    ++e.photos;
    for (std::size_t w = 0; w < o.found_at_width.size(); ++w) e.found_at_width[w] += o.found_at_width[w];
    e.crops_found += o.crop_found;
    e.skipped_unoccluded += o.skipped;
    for (int k = 0; k < kOccluderCount; ++k) e.covered[k] += o.covered[k], e.covered_skipped[k] += o.covered_skipped[k];
    if (o.sharpness >= 0) sharpness.push_back(o.sharpness);
  }
  e.sharpness_median = quantile(sharpness, 0.5);
  e.sharpness_p5 = quantile(sharpness, 0.05);
  return e;
}

}  // namespace emotune
