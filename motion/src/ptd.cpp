#include "emotune/motion/ptd.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include "emotune/core/safe_file.h"
#include "emotune/motion/motion_error.h"
#include "text_numbers.h"

namespace emotune::motion {

namespace {
const std::vector<std::string> kPtdJoints = {"Head",  "Neck",     "LShoulder", "LElbow", "LWrist",
                                             "RShoulder", "RElbow", "RWrist", "Pelvis", "LHip",
                                             "LKnee", "LAnkle",   "RHip",      "RKnee",  "RAnkle"};
// Parents in the file's point order, rooted at the pelvis.
const std::vector<int> kPtdParents = {1, 8, 1, 2, 3, 1, 5, 6, -1, 8, 9, 10, 8, 12, 13};
constexpr int kPtdPoints = 15;
}  // namespace

Motion read_ptd(const std::string& path) {
  const std::string problem = input_file_problem(path);  // a folder, pipe or device is never opened
  if (!problem.empty()) throw MotionFormatError(path, 0, problem);
  std::string text;
  try {
    text = detail::read_text_file(path);
  } catch (const std::runtime_error&) {
    throw MotionFormatError(path, 0, "cannot read the file");
  }
  const auto lines = detail::split_lines(text);
  if (lines.empty()) throw MotionFormatError(path, 1, "empty file: expected the frame count");
  const auto count_tokens = detail::split_tokens(lines[0]);
  double count = 0;
  if (count_tokens.size() != 1 || !detail::parse_finite(count_tokens[0], &count) || count < 0 ||
      count != std::floor(count))
    throw MotionFormatError(path, 1, "first line must be the frame count");
  if (count == 0) throw MotionFormatError(path, 1, "zero frames");
  // 45 values of at least one character and a separator each: storage for more frames
  // than the rest of the file holds is never allocated (such a count ends as a truncated
  // file below).
  const std::size_t bytes_left = lines.size() > 1 ? static_cast<std::size_t>(text.data() + text.size() - lines[1].data()) : 0;
  const double fit = std::floor((static_cast<double>(bytes_left) + 1.0) / (2.0 * 3 * kPtdPoints));
  if (count > std::numeric_limits<int>::max())
    throw MotionFormatError(path, 1, "frame count " + std::string(count_tokens[0]) + " is more than " +
                                         std::to_string(std::numeric_limits<int>::max()));
  const int frames = static_cast<int>(count);

  // File order -> a parents-first order (the pelvis first) for the skeleton.
  const std::vector<int> order = {8, 1, 0, 2, 3, 4, 5, 6, 7, 9, 10, 11, 12, 13, 14};
  std::vector<int> position_in_order(kPtdPoints);
  for (int i = 0; i < kPtdPoints; ++i) position_in_order[order[i]] = i;

  // One row more than fits, so the first bad line is reported as such.
  Matrix positions(static_cast<Eigen::Index>(std::min(count, fit + 1)), 3 * kPtdPoints);
  int frame = 0;
  for (std::size_t index = 1; index < lines.size() && frame < positions.rows(); ++index) {
    const auto tokens = detail::split_tokens(lines[index]);
    const int line_number = static_cast<int>(index) + 1;
    if (tokens.empty()) continue;
    if (tokens.size() != 3 * kPtdPoints)
      throw MotionFormatError(path, line_number, "frame " + std::to_string(frame + 1) + " has " +
                                                     std::to_string(tokens.size()) + " values, expected 45 (15 points x 3)");
    for (int point = 0; point < kPtdPoints; ++point) {
      double xyz[3];
      for (int k = 0; k < 3; ++k)
        if (!detail::parse_finite(tokens[3 * point + k], &xyz[k]))
          throw MotionFormatError(path, line_number, "frame " + std::to_string(frame + 1) + ": '" +
                                                         std::string(tokens[3 * point + k]) + "' is not a finite number");
      const int j = position_in_order[point];
      positions(frame, 3 * j) = xyz[0];       // Z up -> Y up: (x, y, z) -> (x, z, -y)
      positions(frame, 3 * j + 1) = xyz[2];
      positions(frame, 3 * j + 2) = -xyz[1];
    }
    ++frame;
  }
  if (frame < frames)
    throw MotionFormatError(path, static_cast<int>(lines.size()),
                            "file ends early (truncated?): " + std::to_string(frame) + " of " + std::to_string(frames) + " frames");

  std::vector<std::string> names;
  std::vector<int> parents;
  for (int i = 0; i < kPtdPoints; ++i) {
    names.push_back(kPtdJoints[order[i]]);
    const int parent = kPtdParents[order[i]];
    parents.push_back(parent < 0 ? -1 : position_in_order[parent]);
  }
  Motion m;
  Eigen::MatrixX3d rest(kPtdPoints, 3);
  for (int j = 0; j < kPtdPoints; ++j) rest.row(j) = positions.block<1, 3>(0, 3 * j);
  m.skeleton = skeleton_from_positions(names, parents, rest);
  m.positions = std::move(positions);
  m.frame_rate = 60.0;
  m.metres_per_unit = 0.0254;
  return m;
}

}  // namespace emotune::motion
