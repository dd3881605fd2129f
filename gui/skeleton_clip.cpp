#include "skeleton_clip.h"

#include <algorithm>
#include <cmath>

namespace emotune::studio {

int SkeletonClip::frame_at(double seconds) const {
  return std::clamp(int(std::lround(seconds * fps)), 0, std::max(0, frame_count() - 1));
}

std::vector<double> joint_speeds(const SkeletonClip& clip, int joint) {
  std::vector<double> speeds;
  if (clip.frames.size() < 2 || joint < 0) return speeds;
  speeds.reserve(clip.frames.size());
  for (size_t f = 0; f + 1 < clip.frames.size(); ++f)
    speeds.push_back((clip.frames[f + 1][joint] - clip.frames[f][joint]).length() * clip.fps);
  speeds.push_back(speeds.back());
  return speeds;
}

}  // namespace emotune::studio
