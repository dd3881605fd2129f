#pragma once
// A joint hierarchy as BVH describes it: names, parents, rest offsets, the channels each
// joint animates (in file order, which is also the order rotations are applied) and end
// sites. Joints are stored parents-first, so joints[i].parent < i.
//
// Thread safety: plain values (a Skeleton is a vector of joints: cheap for the usual few
// dozen); const members and free functions may be called from many threads at once.
#include <string>
#include <vector>

#include <Eigen/Dense>

namespace emotune::motion {

enum class Channel { Xposition, Yposition, Zposition, Xrotation, Yrotation, Zrotation };

// "Xposition" ... "Zrotation" <-> Channel. parse_channel returns false for any other name.
bool parse_channel(const std::string& name, Channel* out);
const char* channel_name(Channel c);
inline bool is_rotation(Channel c) { return c >= Channel::Xrotation; }
inline int channel_axis(Channel c) { return static_cast<int>(c) % 3; }  // 0 = X, 1 = Y, 2 = Z

struct Joint {
  std::string name;
  int parent = -1;                        // -1 for the root
  Eigen::Vector3d offset = Eigen::Vector3d::Zero();
  std::vector<Channel> channels;
  std::vector<Eigen::Vector3d> end_sites;  // offsets of the End Site blocks of this joint
};

struct Skeleton {
  std::vector<Joint> joints;

  int joint_count() const { return static_cast<int>(joints.size()); }
  int channel_count() const;                 // sum of all joints' channels
  std::vector<int> channel_starts() const;   // first column of each joint in a frame row
  std::vector<int> parents() const;          // joints[i].parent for every i
  int find(const std::string& name) const;   // index, or -1
  std::vector<std::string> names() const;
};

// True when both have the same joint names, parents and channel layouts (offsets may
// differ: BVH files of one actor often differ in the root offset only).
bool same_hierarchy(const Skeleton& a, const Skeleton& b);

// A skeleton for data that has only joint positions (PTD, CSV): given names and parents,
// offsets from `rest_positions` (J x 3), three position channels on the root and
// ZXY rotations on every joint.
Skeleton skeleton_from_positions(const std::vector<std::string>& names,
                                 const std::vector<int>& parents,
                                 const Eigen::MatrixX3d& rest_positions);

}  // namespace emotune::motion
