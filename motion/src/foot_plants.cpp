#include "emotune/motion/foot_plants.h"

#include <algorithm>
#include <cmath>
#include <limits>

namespace emotune::motion {

namespace {
constexpr int kPlantingPasses = 8;
constexpr double kPi = 3.14159265358979323846;
Eigen::Vector3d at(const Matrix& p, Eigen::Index f, int j) { return p.block<1, 3>(f, 3 * j).transpose(); }
double smoothstep(double u) {
  u = std::clamp(u, 0.0, 1.0);
  return u * u * (3 - 2 * u);
}
}  // namespace

std::vector<std::vector<Stance>> find_stances(const Matrix& positions, const std::vector<Leg>& legs, int root_joint,
                                              double frame_rate, double stance_share) {
  std::vector<std::vector<Stance>> stances(legs.size());
  const Eigen::Index n = positions.rows();
  if (legs.size() != 2 || n < 3 || !(frame_rate > 0)) return stances;
  auto ground = [&](Eigen::Index f, int j) { return Eigen::Vector2d(positions(f, 3 * j), positions(f, 3 * j + 2)); };
  const double duration = (n - 1) / frame_rate;
  const double travel = (ground(n - 1, root_joint) - ground(0, root_joint)).norm() / duration;
  if (travel < kMinPlantingTravelSpeed || travel > kMaxPlantingTravelSpeed) return stances;
  // d: how far the first toe is ahead of the second along the root's travel over a second.
  const Eigen::Index half = std::max<Eigen::Index>(1, static_cast<Eigen::Index>(std::lround(frame_rate / 2)));
  Vector d(n);
  for (Eigen::Index f = 0; f < n; ++f) {
    Eigen::Vector2d heading =
        ground(std::min(f + half, n - 1), root_joint) - ground(std::max<Eigen::Index>(f - half, 0), root_joint);
    if (heading.norm() < 1e-9) heading = ground(n - 1, root_joint) - ground(0, root_joint);
    d[f] = (ground(f, legs[0].toe) - ground(f, legs[1].toe)).dot(heading.normalized());
  }
  const double turn = 0.2 * (d.maxCoeff() - d.minCoeff());
  if (!(turn > 0)) return stances;
  // Extrema by hysteresis: a candidate counts once d has come back from it by `turn`.
  std::vector<Eigen::Index> extrema;
  std::vector<bool> front;  // at this extremum the first leg is in front (a maximum)
  Eigen::Index high = 0, low = 0;
  int direction = 0;  // +1 after a minimum (rising), -1 after a maximum
  for (Eigen::Index f = 1; f < n; ++f) {
    if (d[f] > d[high]) high = f;
    if (d[f] < d[low]) low = f;
    if (direction >= 0 && d[high] - d[f] > turn) {
      extrema.push_back(high), front.push_back(true), direction = -1, low = f;
    } else if (direction <= 0 && d[f] - d[low] > turn) {
      extrema.push_back(low), front.push_back(false), direction = +1, high = f;
    }
  }
  // A wobble of d is no step: while two extrema are closer than a third of the median
  // gap, drop that pair (at an end, the one extremum), which keeps them alternating.
  for (;;) {
    if (extrema.size() < 3) break;
    std::vector<Eigen::Index> gaps;
    for (std::size_t k = 0; k + 1 < extrema.size(); ++k) gaps.push_back(extrema[k + 1] - extrema[k]);
    std::vector<Eigen::Index> sorted = gaps;
    std::nth_element(sorted.begin(), sorted.begin() + sorted.size() / 2, sorted.end());
    const auto shortest = std::min_element(gaps.begin(), gaps.end()) - gaps.begin();
    if (3 * gaps[shortest] >= sorted[sorted.size() / 2]) break;
    const auto k = static_cast<std::ptrdiff_t>(shortest);
    const std::ptrdiff_t last = static_cast<std::ptrdiff_t>(extrema.size()) - 1;
    const std::ptrdiff_t from = k == 0 ? 0 : k + 1 == last ? last : k, count = k == 0 || k + 1 == last ? 1 : 2;
    extrema.erase(extrema.begin() + from, extrema.begin() + from + count);
    front.erase(front.begin() + from, front.begin() + from + count);
  }
  for (std::size_t k = 0; k + 1 < extrema.size(); ++k) {
    const Eigen::Index from = extrema[k], to = extrema[k + 1];
    // The stance: the half-cycle's middle, 2 x stance_share of its length (wider for a walk's double support).
    const double middle = 0.5 * static_cast<double>(from + to), half_length = stance_share * static_cast<double>(to - from);
    // In front at `from`, behind at `to`: the leg in front at `from` stands.
    stances[front[k] ? 0 : 1].push_back({std::max<Eigen::Index>(std::lround(middle - half_length), 0),
                                         std::min<Eigen::Index>(std::lround(middle + half_length), n - 1)});
  }
  return stances;
}

void plant_feet(Matrix& positions, const std::vector<Leg>& legs, const std::vector<std::vector<Stance>>& stances,
                double floor, double clearance, double swing_height, int blend_frames) {
  const Eigen::Index n = positions.rows();
  for (std::size_t i = 0; i < legs.size() && i < stances.size(); ++i) {
    const Leg& leg = legs[i];
    std::vector<Stance> own = stances[i];
    if (own.empty()) continue;
    // Per stance: the held ankle and foot (toe - ankle), and the ankle's correction at its ends.
    std::vector<Eigen::Vector3d> ankle(own.size()), foot(own.size()), start(own.size()), end(own.size());
    for (std::size_t k = 0; k < own.size(); ++k) {
      const Eigen::Index middle = (own[k].first + own[k].last) / 2;
      ankle[k] = at(positions, middle, leg.ankle);
      foot[k] = at(positions, middle, leg.toe) - ankle[k];
      const double low = std::min(ankle[k].y(), ankle[k].y() + foot[k].y());
      if (std::isfinite(floor)) ankle[k].y() -= std::clamp(low - (floor + clearance), 0.0, std::max(low - floor, 0.0));
      // The stance: the frames around its middle in which the leg reaches its pin.
      auto reaches = [&](Eigen::Index f) {
        const Eigen::Vector3d hip = at(positions, f, leg.hip), knee = at(positions, f, leg.knee);
        return (ankle[k] - hip).norm() <= (knee - hip).norm() + (at(positions, f, leg.ankle) - knee).norm();
      };
      Eigen::Index first = middle, last = middle;
      while (first > own[k].first && reaches(first - 1)) --first;
      while (last < own[k].last && reaches(last + 1)) ++last;
      own[k] = {first, last};
      start[k] = ankle[k] - at(positions, own[k].first, leg.ankle);
      end[k] = ankle[k] - at(positions, own[k].last, leg.ankle);
    }
    // Per swing (between stances k and k + 1): what lifts its toe to `swing_height` above
    // the floor at mid-swing, where the blend keeps it lower.
    std::vector<double> lift(own.size(), 0.0);
    for (std::size_t k = 0; k + 1 < own.size() && std::isfinite(floor); ++k) {
      double highest = -std::numeric_limits<double>::infinity();
      for (Eigen::Index f = own[k].last; f <= own[k + 1].first; ++f) highest = std::max(highest, positions(f, 3 * leg.toe + 1));
      lift[k] = std::max(0.0, floor + swing_height - highest);
    }
    const Eigen::Index lead = own.front().last - own.front().first + 1;  // frames to blend in and out over
    for (Eigen::Index f = 0; f < n; ++f) {
      // The stance at or after f, and whether f is inside it.
      std::size_t k = 0;
      while (k < own.size() && own[k].last < f) ++k;
      const bool standing = k < own.size() && own[k].first <= f;
      Eigen::Vector3d correction;
      if (standing) {
        correction = ankle[k] - at(positions, f, leg.ankle);
      } else if (k == 0) {
        correction = start[0] * smoothstep(1.0 - static_cast<double>(own[0].first - f) / lead);
      } else if (k == own.size()) {
        correction = end.back() * smoothstep(1.0 - static_cast<double>(f - own.back().last) / lead);
      } else {
        const double u = static_cast<double>(f - own[k - 1].last) / static_cast<double>(own[k].first - own[k - 1].last);
        correction = end[k - 1] + (start[k] - end[k - 1]) * smoothstep(u);
        correction.y() += lift[k - 1] * std::pow(std::sin(kPi * u), 2);
      }
      // The foot's direction: the stance's inside it, turning there over blend_frames outside.
      const Eigen::Vector3d own_foot = at(positions, f, leg.toe) - at(positions, f, leg.ankle);
      std::size_t nearest = k < own.size() ? k : own.size() - 1;
      Eigen::Index gap = standing ? 0 : std::max<Eigen::Index>(own[nearest].first - f, f - own[nearest].last);
      if (!standing && k > 0 && f - own[k - 1].last < gap) nearest = k - 1, gap = f - own[k - 1].last;
      const double weight = smoothstep(1.0 - static_cast<double>(gap) / (blend_frames + 1));
      Eigen::Vector3d direction = own_foot + (foot[nearest] - own_foot) * weight;
      if (direction.norm() < 1e-12) direction = own_foot;
      reach_ankle(positions, f, leg, at(positions, f, leg.ankle) + correction,
                  direction.normalized() * own_foot.norm());
    }
  }
  keep_feet_above_floor(positions, legs, floor);
}

void plant_walking_feet(Motion& motion, int root_joint, double floor, double max_joint_speed) {
  const std::vector<Leg> legs = find_legs(motion.skeleton);
  const Matrix original = motion.positions * motion.metres_per_unit;
  auto stances = find_stances(original, legs, root_joint, motion.frame_rate);
  if (std::all_of(stances.begin(), stances.end(), [](const auto& s) { return s.empty(); })) return;
  // The fastest a leg's joint (knee, ankle, toe) moves between frames f and f + 1, m/s.
  auto leg_speed = [&](const Matrix& p, const Leg& leg, Eigen::Index f) {
    double fastest = 0.0;
    for (int j : {leg.knee, leg.ankle, leg.toe})
      fastest = std::max(fastest, (p.block<1, 3>(f + 1, 3 * j) - p.block<1, 3>(f, 3 * j)).norm() * motion.frame_rate);
    return fastest;
  };
  // A leg's speed limit: the training maximum, or its own unplanted peak where that is higher.
  std::vector<double> limits(legs.size(), max_joint_speed);
  for (std::size_t i = 0; i < legs.size() && max_joint_speed > 0; ++i)
    for (Eigen::Index f = 0; f + 1 < original.rows(); ++f) limits[i] = std::max(limits[i], leg_speed(original, legs[i], f));
  Matrix planted;
  for (int pass = 0;; ++pass) {
    planted = original;
    plant_feet(planted, legs, stances, floor);
    // Where a planted leg outruns its limit, the stances next to the frame give up two
    // frames each and leave its swing more time; a stance that gets too short is dropped.
    bool fast = false;
    for (std::size_t i = 0; i < legs.size(); ++i) {
      std::vector<Stance>& own = stances[i];
      for (Eigen::Index f = 0; f + 1 < planted.rows() && max_joint_speed > 0; ++f) {
        if (leg_speed(planted, legs[i], f) <= limits[i]) continue;
        fast = true;
        std::size_t k = 0;
        while (k < own.size() && own[k].last < f) ++k;
        if (k < own.size()) own[k].first += 2;
        if (k > 0) own[k - 1].last -= 2;
        if (k < own.size() && own[k].first <= f) own[k].last -= 2;  // inside a stance: it shrinks from both ends
      }
      own.erase(std::remove_if(own.begin(), own.end(), [](const Stance& s) { return s.last - s.first < 2; }), own.end());
    }
    if (!fast) break;
    if (pass == kPlantingPasses) {
      planted = original;  // still too fast: the motion as it was
      break;
    }
  }
  motion.positions = planted / motion.metres_per_unit;
}

}  // namespace emotune::motion
