#include "emotune/face/closed_loop_calibration.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>
#include <utility>

namespace emotune {

ClosedLoopCalibration::ClosedLoopCalibration(cv::Mat image, std::shared_ptr<const FaceModel> model,
                                             std::optional<LandmarkDetector> verifier)
    : image_(std::move(image)), model_(std::move(model)), verifier_(std::move(verifier)),
      redetectors_(verifier_ ? std::make_unique<DetectorPool>(*verifier_, 1) : nullptr) {}

void ClosedLoopCalibration::set_settings(const EditCalibration& settings) {
  settings_ = settings;
  std::sort(settings_.nodes.begin(), settings_.nodes.end());
  settings_.nodes.erase(std::remove(settings_.nodes.begin(), settings_.nodes.end(), 0.0), settings_.nodes.end());
  forget();
}

void ClosedLoopCalibration::set_faces(std::vector<Face> faces) {
  faces_ = std::move(faces);
  forget();
}

void ClosedLoopCalibration::forget() {
  nodes_.assign(faces_.size(), {});
  reached_.assign(faces_.size(), {});
}

cv::Mat ClosedLoopCalibration::edited_grey(const EditedCrop& edited) const {
  std::call_once(grey_once_, [this] { grey_ = landmark_grey(image_).clone(); });
  cv::Mat whole = grey_.clone();
  landmark_grey(edited.pixels).copyTo(whole(edited.crop));
  return whole;
}

cv::Rect ClosedLoopCalibration::redetected_box(int face, const EditedCrop& edited) const {
  const cv::Rect& box = faces_.at(static_cast<std::size_t>(face)).box;
  const cv::Mat whole = edited_grey(edited);  // the whole photo: the HOG pyramid depends on its size
  DetectorPool::Lease lease(*redetectors_);
  const std::vector<cv::Rect> found = lease.detector().boxes_nearby(whole, box);
  const cv::Rect* again = overlapping_box(found, box);
  return again ? *again : box;
}

double ClosedLoopCalibration::change_in(int face, const EditedCrop& edited, const cv::Rect& box) const {
  const Face& f = faces_.at(static_cast<std::size_t>(face));
  Landmarks fitted;
  if (box == f.box) {
    fitted = verifier_->fit(edited.pixels, box - edited.crop.tl());
  } else {  // another box may read pixels beyond the crop: fitted on the whole photo
    fitted = verifier_->fit(edited_grey(edited), box);
    const cv::Point2f origin(static_cast<float>(edited.crop.x), static_cast<float>(edited.crop.y));
    for (cv::Point2f& p : fitted) p -= origin;
  }
  return model_->score(edited.pixels, fitted).strength - f.strength;
}

double ClosedLoopCalibration::verified_change(int face, const EditedCrop& edited, bool redetect) const {
  const cv::Rect& box = faces_.at(static_cast<std::size_t>(face)).box;
  return change_in(face, edited, redetect ? redetected_box(face, edited) : box);
}

bool ClosedLoopCalibration::redetects(double node) const {
  const double from = node < 0 ? settings_.redetect_from_less_happy : settings_.redetect_from;
  return from > 0 && std::abs(node) >= from;
}

std::optional<double> ClosedLoopCalibration::calibrated_change(int face, double delta) const {
  if (!active()) return std::nullopt;
  std::lock_guard<std::mutex> lock(mutex_);
  const auto& nodes = nodes_.at(static_cast<std::size_t>(face));
  if (const auto it = nodes.find(delta); it != nodes.end()) return it->second.box_change;
  return std::nullopt;
}

// The re-fitted change is a jumpy, roughly linear function of the gain (the predictor's
// regression trees respond in steps): from first_gain, fit achieved = k * g by least
// squares through the origin (an unwarped face re-fits to itself) over the gains tried so
// far, try delta / k next, and keep the tried gain whose verified change came closest:
// what the calibration returns is always a gain it has checked. A face that falls short
// even at max_gain tries halved gains next (its change often peaks below max_gain), up to
// max_steps re-fits.
ClosedLoopCalibration::Calibrated ClosedLoopCalibration::calibrate_node(int face, double delta, double target,
                                                                       double ceiling, const EditAtGain& edit) const {
  EditedCrop edited;  // the edit at the gain kept
  Calibrated c = calibrate_with(face, delta, target, ceiling, false, edit, &edited);
  if (!redetects(delta) || edited.pixels.empty()) return c;
  // The final check with the HOG detector run again: a moved HOG box re-fits the edit
  // differently (the same box re-fits it exactly as the calibration saw).
  const cv::Rect& box = faces_[static_cast<std::size_t>(face)].box;
  cv::Rect found = box;
  try {
    found = redetected_box(face, edited);
  } catch (const InvalidArgument&) {
    return c;  // degenerate: keep what the box re-fit saw
  }
  return found == box ? c : calibrate_with(face, delta, target, ceiling, true, edit);
}

ClosedLoopCalibration::Calibrated ClosedLoopCalibration::calibrate_with(int face, double delta, double target,
                                                                       double ceiling, bool redetect,
                                                                       const EditAtGain& edit,
                                                                       EditedCrop* kept) const {
  const double max_gain = delta < 0 ? settings_.max_gain_less_happy : settings_.max_gain;
  double g = std::clamp(settings_.first_gain, 0.25, max_gain);
  // What the box re-fit measured is known for the gain kept (0 when none re-fitted).
  const auto box_change = [&](double change) { return redetect ? std::nullopt : std::optional<double>(change); };
  Calibrated best{g, 0.0, box_change(0.0)};
  double best_error = std::numeric_limits<double>::infinity();
  bool best_acceptable = false;
  // Tries the gain g; false when the edit or its re-fit came out degenerate (no eyes apart,
  // no mouth to crop: warp no further). An acceptable change (the sign of target, below
  // the ceiling) beats any other, then the closest wins.
  double a = 0;
  const auto try_gain = [&] {
    EditedCrop edited;
    try {
      edited = edit(face, delta, g);
      a = verified_change(face, edited, redetect);
    } catch (const InvalidArgument&) {
      return false;
    }
    const double error = std::abs(a - target);
    const bool acceptable = a * target > 0 && std::abs(a) < ceiling;
    if (acceptable > best_acceptable || (acceptable == best_acceptable && error < best_error)) {
      best_error = error, best = {g, a, box_change(a)}, best_acceptable = acceptable;
      if (kept) *kept = std::move(edited);
    }
    return true;
  };
  double sum_ag = 0, sum_gg = 0, lowest = g;
  bool halving = false;
  for (int step = 0; step < std::max(settings_.max_steps, 1); ++step) {
    if (!try_gain()) return best;
    if (best_acceptable && best_error <= settings_.tolerance * std::abs(target)) return best;
    sum_ag += a * g;
    sum_gg += g * g;
    const double slope = sum_ag / sum_gg;
    // A slope of the wrong sign or tiny: the face barely responds; try more displacement.
    double next = std::clamp(slope * target > 0 ? target / slope : 2.0 * g, 0.25, max_gain);
    // The same gain again (short even at max_gain): the re-fitted change often falls again
    // at large gains (the predictor loses the mouth), so try half the smallest gain tried,
    // and halve on only while that came closer.
    lowest = std::min(lowest, g);
    if (halving && best.gain != g) break;  // the last halving did not come closer
    halving = std::abs(next - g) < 0.02 || halving;
    if (halving) next = 0.5 * lowest;
    if (next < 0.25) break;
    g = next;
  }
  // Nothing acceptable (every change of the wrong sign, or beyond what the face reaches
  // at the outer node): smaller warps, which such faces often see the right way.
  lowest = std::min(lowest, g);
  for (int extra = 0; extra < settings_.extra_steps && !best_acceptable; ++extra) {
    g = 0.5 * lowest;
    if (g < 0.05 || !try_gain()) break;
    lowest = g;
  }
  return best;
}

ClosedLoopCalibration::Calibrated ClosedLoopCalibration::node(int face, double node, const EditAtGain& edit) const {
  {
    std::lock_guard<std::mutex> lock(mutex_);
    const auto& nodes = nodes_.at(static_cast<std::size_t>(face));
    if (const auto it = nodes.find(node); it != nodes.end()) return it->second;
  }
  // A node inside the reach node aims below what the face reaches there, so a face that
  // cannot reach the reach node still changes more for a larger request (monotone)
  // instead of reaching its limit already at the inner nodes.
  double target = node, ceiling = std::numeric_limits<double>::infinity();
  const double reach_node = settings_.reach_node;
  if (reach_node > 0 && std::abs(node) < reach_node) {
    const double reached = reach(face, node > 0 ? reach_node : -reach_node, edit);
    if (reached * node > 0 && std::abs(reached) < reach_node) {
      target = std::copysign(std::min(std::abs(node), std::abs(reached) * std::sqrt(std::abs(node) / reach_node)), node);
      ceiling = std::abs(reached);
    }
  }
  // Calibrated outside the lock (other faces and nodes go on); two threads asking for the
  // same node compute the same result.
  const Calibrated c = calibrate_node(face, node, target, ceiling, edit);
  std::lock_guard<std::mutex> lock(mutex_);
  nodes_[static_cast<std::size_t>(face)][node] = c;
  return c;
}

double ClosedLoopCalibration::reach(int face, double node, const EditAtGain& edit) const {
  {
    std::lock_guard<std::mutex> lock(mutex_);
    const auto& reached = reached_.at(static_cast<std::size_t>(face));
    if (const auto it = reached.find(node); it != reached.end()) return it->second;
  }
  // One re-fit at the first gain: a lower bound of what the node's own calibration reaches
  // when the face falls short there (it keeps the closest gain tried, this one included).
  // Never the node's calibration itself, even when cached: the inner nodes' gains must not
  // depend on which node a slider visited first. Re-detected as the node's own check is
  // (redetect_from): a box re-fit's reach that the re-detected box does not see let the
  // inner nodes aim beyond what the outer one ends at.
  const double g = std::clamp(settings_.first_gain, 0.25, settings_.max_gain);
  double change = 0.0;
  try {
    change = verified_change(face, edit(face, node, g), redetects(node));
  } catch (const InvalidArgument&) {
    // degenerate edit or re-fit: no reach known, the inner nodes aim at themselves
  }
  std::lock_guard<std::mutex> lock(mutex_);
  reached_[static_cast<std::size_t>(face)][node] = change;
  return change;
}

double ClosedLoopCalibration::calibrate(int face, double delta, const EditAtGain& edit) const {
  if (face < 0 || face >= static_cast<int>(faces_.size()))
    throw std::out_of_range("FaceEditor: no face " + std::to_string(face));
  if (!active() || delta == 0.0) return 1.0;
  const auto gain = [&](double n) { return node(face, n, edit).gain; };
  // The nodes on delta's side of zero, innermost first.
  std::vector<double> side;
  for (double n : settings_.nodes)
    if (n * delta > 0) side.push_back(n);
  if (delta < 0) std::reverse(side.begin(), side.end());
  if (side.empty()) return gain(delta);  // no nodes: every change calibrated exactly
  const double magnitude = std::abs(delta);
  if (magnitude <= std::abs(side.front())) return gain(side.front());
  for (std::size_t k = 1; k < side.size(); ++k) {
    const double inner = std::abs(side[k - 1]), outer = std::abs(side[k]);
    if (magnitude <= outer) {
      if (magnitude == outer) return gain(side[k]);
      const double t = (magnitude - inner) / (outer - inner);
      return (1 - t) * gain(side[k - 1]) + t * gain(side[k]);
    }
  }
  return gain(side.back());
}

}  // namespace emotune
