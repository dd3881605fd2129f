#pragma once
// PTD files of the Body Movement Library (Ma, Paterson & Pollick 2006): the first line is
// the frame count, then one line per frame of 15 points x (x y z), Z up, inches, 60 Hz.
// Point order: Head, Neck, LShoulder, LElbow, LWrist, RShoulder, RElbow, RWrist, Pelvis,
// LHip, LKnee, LAnkle, RHip, RKnee, RAnkle.
//
// Thread safety: read_ptd reads only its file; calls may run on many threads at once.
#include <string>

#include "emotune/motion/motion.h"

namespace emotune::motion {

// Returns positions converted to Y up (x, z, -y), still in inches (metres_per_unit =
// 0.0254), on a Pelvis-rooted skeleton. MotionFormatError on a bad count line, a frame
// line without 45 finite numbers, fewer frames than announced, zero frames or more than
// 2^31 - 1, and for a file that is not a readable regular file (never opens a pipe or
// device); storage is allocated for no more frames than the rest of the file can hold.
Motion read_ptd(const std::string& path);

}  // namespace emotune::motion
