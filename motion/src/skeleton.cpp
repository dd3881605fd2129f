#include "emotune/motion/skeleton.h"

#include <array>

namespace emotune::motion {

namespace {
constexpr std::array<const char*, 6> kChannelNames = {"Xposition", "Yposition", "Zposition",
                                                      "Xrotation", "Yrotation", "Zrotation"};
}

bool parse_channel(const std::string& name, Channel* out) {
  for (std::size_t i = 0; i < kChannelNames.size(); ++i) {
    if (name == kChannelNames[i]) {
      *out = static_cast<Channel>(i);
      return true;
    }
  }
  return false;
}

const char* channel_name(Channel c) { return kChannelNames[static_cast<std::size_t>(c)]; }

int Skeleton::channel_count() const {
  int n = 0;
  for (const auto& j : joints) n += static_cast<int>(j.channels.size());
  return n;
}

std::vector<int> Skeleton::channel_starts() const {
  std::vector<int> starts;
  int n = 0;
  for (const auto& j : joints) {
    starts.push_back(n);
    n += static_cast<int>(j.channels.size());
  }
  return starts;
}

std::vector<int> Skeleton::parents() const {
  std::vector<int> p;
  for (const auto& j : joints) p.push_back(j.parent);
  return p;
}

int Skeleton::find(const std::string& name) const {
  for (int i = 0; i < joint_count(); ++i)
    if (joints[i].name == name) return i;
  return -1;
}

std::vector<std::string> Skeleton::names() const {
  std::vector<std::string> n;
  for (const auto& j : joints) n.push_back(j.name);
  return n;
}

bool same_hierarchy(const Skeleton& a, const Skeleton& b) {
  if (a.joint_count() != b.joint_count()) return false;
  for (int i = 0; i < a.joint_count(); ++i) {
    const Joint& x = a.joints[i];
    const Joint& y = b.joints[i];
    if (x.name != y.name || x.parent != y.parent || x.channels != y.channels) return false;
  }
  return true;
}

Skeleton skeleton_from_positions(const std::vector<std::string>& names,
                                 const std::vector<int>& parents,
                                 const Eigen::MatrixX3d& rest_positions) {
  Skeleton s;
  for (std::size_t i = 0; i < names.size(); ++i) {
    Joint j;
    j.name = names[i];
    j.parent = parents[i];
    const Eigen::Vector3d p = rest_positions.row(static_cast<Eigen::Index>(i)).transpose();
    j.offset = j.parent < 0 ? p : Eigen::Vector3d(p - rest_positions.row(j.parent).transpose());
    if (j.parent < 0) j.channels = {Channel::Xposition, Channel::Yposition, Channel::Zposition};
    j.channels.insert(j.channels.end(), {Channel::Zrotation, Channel::Xrotation, Channel::Yrotation});
    s.joints.push_back(std::move(j));
  }
  return s;
}

}  // namespace emotune::motion
