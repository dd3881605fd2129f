#pragma once
// CSV export of joint positions: a header "frame,time,<joint>_x,<joint>_y,<joint>_z,..."
// then one row per frame, in the motion's units.
//
// Thread safety: free functions on their arguments; safe to call from many threads at once.
#include <string>

#include "emotune/motion/motion.h"

namespace emotune::motion {

std::string format_csv(const Motion& motion);
// Atomic write (temporary name, then rename; an existing file is replaced: whether it may
// be is the caller's check, check_output_file). Throws FileError naming the file.
void write_csv(const std::string& path, const Motion& motion);

}  // namespace emotune::motion
