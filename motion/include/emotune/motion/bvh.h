#pragma once
// BVH files: the hierarchy and the raw channel values of every frame.
// Reading accepts any channel order and count per joint, per-joint rotation orders,
// End Site blocks, tabs or spaces, CRLF. Every problem (truncated file, wrong number of
// values on a frame line, non-numeric or NaN values, zero frames, unknown channel names,
// repeated channels, duplicate joint names, unbalanced braces, a hierarchy without
// channels, more than 2^31 - 1 frames) is a MotionFormatError with the file, the line and
// the problem. The hierarchy is parsed without recursion, so any nesting depth works
// (memory grows with the joint count only), and storage is allocated for no more frames
// than the rest of the file can hold (a larger Frames: count is a truncated file).
// Accepted with a warning (BvhFile::warnings), as real files and other readers do: blank
// lines after MOTION or Frames:, and one frame line more than Frames: says (checked like
// a frame, then left out).
//
// Thread safety: free functions on their arguments; safe to call from many threads at once.
#include <string>
#include <vector>

#include <Eigen/Dense>

#include "emotune/motion/skeleton.h"

namespace emotune::motion {

struct BvhFile {
  Skeleton skeleton;
  Eigen::MatrixXd channels;   // frames x skeleton.channel_count(), angles in degrees
  double frame_time = 1.0 / 30.0;  // seconds
  std::vector<std::string> warnings;  // "line N: what was accepted"
};

// `name` is used in error messages only.
BvhFile parse_bvh(const std::string& text, const std::string& name);
// parse_bvh of the file's text. Also a MotionFormatError (line 0) for a file that is not a
// readable regular file (never opens a pipe or device).
BvhFile read_bvh(const std::string& path);

// The file text, numbers with 10 significant digits (round trips to ~1e-6 of the
// largest value).
std::string format_bvh(const BvhFile& bvh);
// Atomic write (temporary name, then rename; an existing file is replaced: whether it may
// be is the caller's check). Throws FileError naming the file.
void write_bvh(const std::string& path, const BvhFile& bvh);

}  // namespace emotune::motion
