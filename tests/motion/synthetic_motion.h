#pragma once
// Synthetic BVH takes for tests that must run without ../shared: a small biped that walks
// forward, swinging its arms; speed, swing and tempo grow with the style's level, so an
// emotion model has something real to learn. Deterministic for a given seed.
#include <cmath>
#include <random>
#include <string>

#include "emotune/motion/bvh.h"

namespace emotune::test {

inline motion::Skeleton synthetic_skeleton() {
  using motion::Channel;
  const std::vector<Channel> rot = {Channel::Zrotation, Channel::Xrotation, Channel::Yrotation};
  std::vector<Channel> root = {Channel::Xposition, Channel::Yposition, Channel::Zposition};
  root.insert(root.end(), rot.begin(), rot.end());
  motion::Skeleton s;
  auto add = [&](const std::string& name, int parent, Eigen::Vector3d offset, const std::vector<Channel>& ch) {
    motion::Joint j;
    j.name = name;
    j.parent = parent;
    j.offset = offset;
    j.channels = ch;
    s.joints.push_back(j);
    return s.joint_count() - 1;
  };
  const int hips = add("Hips", -1, {0, 90, 0}, root);
  const int spine = add("Spine", hips, {0, 30, 0}, rot);
  add("Head", spine, {0, 25, 0}, rot);
  const int arm_l = add("UpperArm_L", spine, {18, 20, 0}, rot);
  add("Hand_L", arm_l, {0, -50, 0}, rot);
  const int arm_r = add("UpperArm_R", spine, {-18, 20, 0}, rot);
  add("Hand_R", arm_r, {0, -50, 0}, rot);
  const int leg_l = add("UpperLeg_L", hips, {9, -5, 0}, rot);
  add("Foot_L", leg_l, {0, -80, 0}, rot);
  const int leg_r = add("UpperLeg_R", hips, {-9, -5, 0}, rot);
  add("Foot_R", leg_r, {0, -80, 0}, rot);
  s.joints[2].end_sites.push_back({0, 10, 0});
  return s;
}

// level 0, 1, 2 (e.g. exhausted, normal, active); centimetres, 30 Hz, `frames` frames.
inline motion::BvhFile synthetic_walk(int level, std::uint64_t seed, int frames = 60) {
  std::mt19937_64 random(seed);
  std::normal_distribution<double> noise(0.0, 1.0);
  motion::BvhFile bvh;
  bvh.skeleton = synthetic_skeleton();
  bvh.frame_time = 1.0 / 30.0;
  const double speed = 60.0 + 40.0 * level + 4.0 * noise(random);   // cm/s
  const double swing = 15.0 + 12.0 * level + 2.0 * noise(random);   // degrees
  const double tempo = 1.2 + 0.4 * level + 0.05 * noise(random);    // steps per second
  const double heading = 10.0 * noise(random);                      // degrees of yaw
  const double slouch = 12.0 - 5.0 * level;                         // spine lean, degrees
  bvh.channels = Eigen::MatrixXd::Zero(frames, bvh.skeleton.channel_count());
  const double yaw = heading * M_PI / 180.0;
  for (int f = 0; f < frames; ++f) {
    const double t = f * bvh.frame_time;
    const double phase = std::sin(2 * M_PI * tempo * t);
    Eigen::RowVectorXd row = Eigen::RowVectorXd::Zero(bvh.channels.cols());
    row.head(6) << 30 + speed * t * std::sin(yaw), 90 + 2 * std::abs(phase), 40 + speed * t * std::cos(yaw), 0, 0, heading;
    row.segment(6, 3) << 0, slouch, 0;               // Spine: lean forward (X rotation)
    row.segment(12, 3) << 0, swing * phase, 0;       // UpperArm_L swings about X
    row.segment(15, 3) << 0, -10 * phase, 0;         // Hand_L (elbow)
    row.segment(18, 3) << 0, -swing * phase, 0;      // UpperArm_R
    row.segment(24, 3) << 0, -swing * phase, 0;      // UpperLeg_L
    row.segment(30, 3) << 0, swing * phase, 0;       // UpperLeg_R
    bvh.channels.row(f) = row;
  }
  return bvh;
}

}  // namespace emotune::test
