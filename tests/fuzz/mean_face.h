#pragma once
// The mean of the 68 dlib landmarks over the LFW faces (tests/data/face/mean_shape_68.txt,
// 250 x 250 image coordinates): a plausible face for the face model fuzzer and its seeds.
#include <fstream>
#include <sstream>
#include <stdexcept>
#include <string>

#include "emotune/face/landmark_detector.h"

namespace emotune::fuzz {

inline Landmarks mean_face() {
  Landmarks landmarks;
  std::ifstream in(std::string(EMOTUNE_TEST_DATA_DIR) + "/face/mean_shape_68.txt");
  std::string line;
  std::size_t k = 0;
  while (k < landmarks.size() && std::getline(in, line))
    if (!line.empty() && line[0] != '#') std::istringstream(line) >> landmarks[k].x >> landmarks[k].y, ++k;
  if (k != landmarks.size()) throw std::runtime_error("cannot read the mean face (mean_shape_68.txt)");
  return landmarks;
}

}  // namespace emotune::fuzz
