#pragma once
// BVH texts in the shapes real files come in, written by the tests (no third-party file is
// committed): a CMU-like 31-joint skeleton in ASF units with zero-length helper bones and a
// T-pose first frame, a Mixamo-like 65-joint skeleton with fingers in centimetres, and any
// of them in other units or Z up. Every skeleton is described in metres, Y up; the writer
// converts: offsets and root positions to the unit, and for Z up the whole file turned by
// C = (x, y, z) -> (x, -z, y), rotation channels conjugated (X stays X, Y becomes Z, Z
// becomes -Y), so the world positions of the written file are exactly C times the Y-up
// ones.
#include <cmath>
#include <cstdio>
#include <string>
#include <vector>

#include <Eigen/Dense>

#include "emotune/motion/bvh.h"

namespace emotune::test {

struct RealJoint {
  std::string name;
  int parent;
  Eigen::Vector3d offset;  // metres, Y up
  bool end_site = false;   // a leaf with an End Site 5 cm further along its bone
};

// CMU's 31 joints (cgspeed conversions): Hips; LHipJoint, LeftUpLeg .. LeftToeBase; the
// right leg; LowerBack, Spine, Spine1, Neck, Neck1, Head; both arms with shoulder, arm,
// forearm, hand, finger base, index and thumb. LHipJoint, RHipJoint, LowerBack, Neck,
// the shoulders, finger bases and thumbs have OFFSET 0 0 0, as in the CMU files.
inline std::vector<RealJoint> cmu_like_joints() {
  const double u = 0.0254 / 0.45;  // offsets below are CMU's, in ASF units
  std::vector<RealJoint> j;
  auto add = [&](const std::string& name, int parent, double x, double y, double z, bool end = false) {
    j.push_back({name, parent, Eigen::Vector3d(x, y, z) * u, end});
    return static_cast<int>(j.size()) - 1;
  };
  const int hips = add("Hips", -1, 0, 0, 0);
  for (int side : {+1, -1}) {
    const std::string s = side > 0 ? "Left" : "Right";
    const int hip = add(side > 0 ? "LHipJoint" : "RHipJoint", hips, 0, 0, 0);
    const int up = add(s + "UpLeg", hip, 1.65 * side, -1.80, 0.62);
    const int leg = add(s + "Leg", up, 2.60 * side, -7.14, 0);
    const int foot = add(s + "Foot", leg, 2.49 * side, -6.85, 0);
    add(s + "ToeBase", foot, 0.20 * side, -0.54, 2.15, true);
  }
  const int lower_back = add("LowerBack", hips, 0, 0, 0);
  const int spine = add("Spine", lower_back, 0.03, 2.04, -0.19);
  const int spine1 = add("Spine1", spine, 0.06, 2.05, -0.04);
  const int neck = add("Neck", spine1, 0, 0, 0);
  const int neck1 = add("Neck1", neck, -0.05, 1.75, 0.17);
  add("Head", neck1, 0.10, 1.76, -0.12, true);
  for (int side : {+1, -1}) {
    const std::string s = side > 0 ? "Left" : "Right";
    const int shoulder = add(s + "Shoulder", spine1, 0, 0, 0);
    const int arm = add(s + "Arm", shoulder, 3.36 * side, 1.20, -0.31);
    const int fore = add(s + "ForeArm", arm, 4.98 * side, 0, 0);
    const int hand = add(s + "Hand", fore, 3.48 * side, 0, 0);
    const int base = add(s + "FingerBase", hand, 0, 0, 0);
    add(s + "HandIndex1", base, 0.72 * side, 0, 0, true);
    add(side > 0 ? "LThumb" : "RThumb", hand, 0, 0, 0, true);
  }
  return j;
}

// Mixamo's 65 joints ("mixamorig:" names): hips, three spine joints, neck, head and
// HeadTop_End; per arm shoulder, arm, forearm, hand and five fingers of four joints;
// per leg up-leg, leg, foot, toe base and toe end. Centimetre-sized proportions.
inline std::vector<RealJoint> mixamo_like_joints() {
  std::vector<RealJoint> j;
  auto add = [&](const std::string& name, int parent, double x, double y, double z, bool end = false) {
    j.push_back({"mixamorig:" + name, parent, Eigen::Vector3d(x, y, z) / 100.0, end});
    return static_cast<int>(j.size()) - 1;
  };
  const int hips = add("Hips", -1, 0, 100, 0);
  const int spine = add("Spine", hips, 0, 9.9, -0.5);
  const int spine1 = add("Spine1", spine, 0, 11.6, 0);
  const int spine2 = add("Spine2", spine1, 0, 13.2, 0);
  const int neck = add("Neck", spine2, 0, 14.9, 0.9);
  const int head = add("Head", neck, 0, 9.2, 3.0);
  add("HeadTop_End", head, 0, 18.4, 6.1);
  const char* fingers[] = {"Thumb", "Index", "Middle", "Ring", "Pinky"};
  for (int side : {+1, -1}) {
    const std::string s = side > 0 ? "Left" : "Right";
    const int shoulder = add(s + "Shoulder", spine2, 6.1 * side, 12.9, 0);
    const int arm = add(s + "Arm", shoulder, 12.9 * side, 0, 0);
    const int fore = add(s + "ForeArm", arm, 27.4 * side, 0, 0);
    const int hand = add(s + "Hand", fore, 27.7 * side, 0, 0);
    for (int f = 0; f < 5; ++f) {
      int joint = add(s + "Hand" + fingers[f] + "1", hand, (f == 0 ? 3.0 : 9.5) * side, -0.5, 3.0 - 1.5 * f);
      for (int k = 2; k <= 4; ++k)
        joint = add(s + "Hand" + fingers[f] + std::to_string(k), joint, 3.0 * side, 0, 0, k == 4);
    }
  }
  for (int side : {+1, -1}) {
    const std::string s = side > 0 ? "Left" : "Right";
    const int up = add(s + "UpLeg", hips, 9.1 * side, -6.7, -0.1);
    const int leg = add(s + "Leg", up, 0, -42.4, 0.3);
    const int foot = add(s + "Foot", leg, 0, -40.6, -2.9);
    const int toe = add(s + "ToeBase", foot, 0, -8.6, 10.6);
    add(s + "Toe_End", toe, 0, 0, 8.0);
  }
  return j;
}

// A chain of `depth` joints, each 1 cm above its parent: the deepest hierarchy a reader
// may meet.
inline std::string deep_chain_bvh(int depth, int frames = 2) {
  std::string text = "HIERARCHY\nROOT j0\n{\nOFFSET 0 0 0\nCHANNELS 3 Xposition Yposition Zposition\n";
  for (int d = 1; d < depth; ++d)
    text += "JOINT j" + std::to_string(d) + "\n{\nOFFSET 0 1 0\nCHANNELS 0\n";
  text += "End Site\n{\nOFFSET 0 1 0\n}\n";
  for (int d = 0; d < depth; ++d) text += "}\n";
  text += "MOTION\nFrames: " + std::to_string(frames) + "\nFrame Time: 0.033333\n";
  for (int f = 0; f < frames; ++f) text += std::to_string(f) + " 0 0\n";
  return text;
}

struct BvhStyle {
  double metres_per_unit = 0.01;
  bool z_up = false;
  bool t_pose_first = false;   // frame 1 is the rest pose (all rotations zero)
  double speed = 1.0;          // tempo and travel factor
  double amplitude = 1.0;      // swing factor
  double phase = 0.0;          // radians, so takes of a class differ
};

// A walk-like motion on `joints`: root travel along +Z at 1.2 m/s x speed, legs, knees and
// arms swinging by name (UpLeg / Leg / Arm / ForeArm / Spine), 30 Hz. Rotation channels
// ZXY on every joint, positions on the root.
inline motion::BvhFile real_format_walk(const std::vector<RealJoint>& joints, int frames, const BvhStyle& style = {}) {
  using motion::Channel;
  motion::BvhFile bvh;
  bvh.frame_time = 1.0 / 30.0;
  for (const auto& rj : joints) {
    motion::Joint j;
    j.name = rj.name;
    j.parent = rj.parent;
    j.offset = rj.offset / style.metres_per_unit;
    if (rj.parent < 0) j.channels = {Channel::Xposition, Channel::Yposition, Channel::Zposition};
    j.channels.insert(j.channels.end(), {Channel::Zrotation, Channel::Xrotation, Channel::Yrotation});
    if (rj.end_site) j.end_sites.push_back(rj.offset.normalized() * 0.05 / style.metres_per_unit);
    bvh.skeleton.joints.push_back(j);
  }
  const int J = static_cast<int>(joints.size());
  const double hips_height = -std::min(0.0, [&] {  // the rest pose's lowest point below the root
    double low = 0.0;
    std::vector<double> y(J, 0.0);
    for (int j = 0; j < J; ++j) {
      y[j] = joints[j].offset.y() + (joints[j].parent >= 0 ? y[joints[j].parent] : 0.0);
      if (joints[j].parent >= 0) low = std::min(low, y[j]);
    }
    return low;
  }()) + 0.05;
  bvh.channels = Eigen::MatrixXd::Zero(frames, bvh.skeleton.channel_count());
  const std::vector<int> starts = bvh.skeleton.channel_starts();
  for (int f = 0; f < frames; ++f) {
    const double t = f * bvh.frame_time;
    const double w = 2 * M_PI * 1.1 * style.speed, a = style.amplitude;
    const double s = std::sin(w * t + style.phase), c = std::cos(w * t + style.phase);
    bvh.channels(f, 0) = 0.0;
    bvh.channels(f, 1) = (hips_height + 0.02 * std::abs(s)) / style.metres_per_unit;
    bvh.channels(f, 2) = 1.2 * style.speed * t / style.metres_per_unit;
    if (style.t_pose_first && f == 0) {
      bvh.channels(f, 2) = 0;
      continue;  // the rest pose: every rotation zero
    }
    for (int j = 0; j < J; ++j) {
      const std::string& n = joints[j].name;
      const double side = n.find("Left") != std::string::npos ? 1.0 : -1.0;
      double z = 0, x = 0, y = 0;  // degrees about Z, X, Y
      auto has = [&](const std::string& tail) {
        return n.size() >= tail.size() && n.compare(n.size() - tail.size(), tail.size(), tail) == 0;
      };
      if (has("UpLeg")) x = 25 * a * s * side;
      else if (has("Leg")) x = 20 * a * (1 + c * side);
      else if (has("ForeArm")) y = -15 * a * (1 + s * side) * side;
      else if (has("Arm")) z = -70 * side, x = -20 * a * s * side;  // arms down from the T-pose, swinging
      else if (has("Spine")) x = 3 * a * std::abs(s), y = 4 * a * s;
      else if (has("Hand")) z = 10 * a * s;
      const int col = starts[j] + (joints[j].parent < 0 ? 3 : 0);
      bvh.channels(f, col) = z, bvh.channels(f, col + 1) = x, bvh.channels(f, col + 2) = y;
    }
  }
  if (style.z_up) {  // C = (x, y, z) -> (x, -z, y); rotations about Y become about Z, about Z about -Y
    const Eigen::Matrix3d C = (Eigen::Matrix3d() << 1, 0, 0, 0, 0, -1, 0, 1, 0).finished();
    for (auto& j : bvh.skeleton.joints) {
      j.offset = C * j.offset;
      for (auto& e : j.end_sites) e = C * e;
    }
    for (int f = 0; f < frames; ++f) {
      const Eigen::Vector3d p = C * bvh.channels.row(f).head<3>().transpose();
      bvh.channels.row(f).head<3>() = p.transpose();
    }
    for (int j = 0; j < J; ++j) {
      auto& ch = bvh.skeleton.joints[j].channels;
      const int col = starts[j] + (joints[j].parent < 0 ? 3 : 0);
      // ZXY -> (-Y)(X)(Z): the file order Yrotation Xrotation Zrotation, Z's angle negated.
      ch[ch.size() - 3] = Channel::Yrotation, ch[ch.size() - 1] = Channel::Zrotation;
      for (int f = 0; f < frames; ++f) {
        const double z = bvh.channels(f, col), y = bvh.channels(f, col + 2);
        bvh.channels(f, col) = -z, bvh.channels(f, col + 2) = y;
      }
    }
  }
  return bvh;
}

}  // namespace emotune::test
