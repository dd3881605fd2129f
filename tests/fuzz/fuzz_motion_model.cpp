// Motion model text -> parse_motion_model, and a model that loads then synthesizes a motion
// at strength 0.5, as `emotune synth` does. ModelFormatError (loading) and InvalidArgument
// (a motion the model cannot make) are the documented refusals; anything else fails the run.
#include <string>

#include "emotune/core/model_io.h"
#include "emotune/core/types.h"
#include "emotune/motion/motion_model_io.h"
#include "emotune/motion/motion_model.h"
#include "fuzz_input.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string text = emotune::fuzz::as_text(data, size);
  emotune::motion::MotionModel model;
  try {
    model = emotune::motion::parse_motion_model(text, emotune::fuzz::model_file_name(text));
  } catch (const emotune::ModelFormatError&) {
    return 0;
  }
  try {
    (void)model.synthesize(0.5);
  } catch (const emotune::InvalidArgument&) {
  }
  return 0;
}
