#include "emotune/motion/motion_csv.h"

#include <cstdio>

#include "text_numbers.h"

namespace emotune::motion {

std::string format_csv(const Motion& motion) {
  std::string out = "frame,time";
  for (const auto& joint : motion.skeleton.joints)
    for (const char* axis : {"_x", "_y", "_z"}) out.append(",").append(joint.name).append(axis);
  out.push_back('\n');
  char buffer[32];
  for (int f = 0; f < motion.frame_count(); ++f) {
    std::snprintf(buffer, sizeof buffer, "%d,%.6f", f, f / motion.frame_rate);
    out.append(buffer);
    for (Eigen::Index c = 0; c < motion.positions.cols(); ++c) {
      std::snprintf(buffer, sizeof buffer, ",%.8g", motion.positions(f, c));
      out.append(buffer);
    }
    out.push_back('\n');
  }
  return out;
}

void write_csv(const std::string& path, const Motion& motion) {
  detail::write_text_file_atomically(path, format_csv(motion));
}

}  // namespace emotune::motion
