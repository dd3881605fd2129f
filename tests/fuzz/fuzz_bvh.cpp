// BVH text -> parse_bvh -> forward kinematics (what every BVH reader of Emotune does).
// MotionFormatError is the documented refusal; anything else fails the run.
#include "emotune/motion/bvh.h"
#include "emotune/motion/motion.h"
#include "emotune/motion/motion_error.h"
#include "fuzz_input.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  try {
    const emotune::motion::BvhFile bvh = emotune::motion::parse_bvh(emotune::fuzz::as_text(data, size), "fuzz.bvh");
    (void)emotune::motion::motion_from_bvh(bvh);
  } catch (const emotune::motion::MotionFormatError&) {
  }
  return 0;
}
