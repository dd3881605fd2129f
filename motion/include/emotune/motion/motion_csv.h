#pragma once
// CSV export of joint positions: a header "frame,time,<joint>_x,<joint>_y,<joint>_z,..."
// then one row per frame, in the motion's units.
#include <string>

#include "emotune/motion/motion.h"

namespace emotune::motion {

std::string format_csv(const Motion& motion);
// Atomic write; throws std::runtime_error naming the file.
void write_csv(const std::string& path, const Motion& motion);

}  // namespace emotune::motion
