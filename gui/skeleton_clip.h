#pragma once
// A motion as Studio shows it: world joint positions per frame, the bone tree, the rate.
#include <QString>
#include <QVector3D>
#include <vector>

namespace emotune::studio {

struct SkeletonClip {
  QString label;                              // shown above the skeleton, e.g. "anger 0.70"
  std::vector<std::vector<QVector3D>> frames;  // frames x joints, metres, Y up
  std::vector<int> parents;                   // per joint, -1 for the root (and no bone drawn)
  int root = 0;                               // the joint that carries the body (labels follow it)
  double fps = 30.0;
  int left_hand = -1, right_hand = -1;        // joint indices, -1 when unknown

  int frame_count() const { return int(frames.size()); }
  double duration() const { return frames.empty() ? 0.0 : (frames.size() - 1) / fps; }
  // The frame shown at `seconds` from the start: the nearest, the last one once it has ended.
  int frame_at(double seconds) const;
};

// Speed of joint `joint` at each frame (metres per second, forward differences; the last
// frame repeats the one before). Empty when the clip has fewer than two frames.
std::vector<double> joint_speeds(const SkeletonClip& clip, int joint);

}  // namespace emotune::studio
