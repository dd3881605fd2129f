#pragma once
// Motion model files: YAML (or any format core's model_io reads), format
// "emotune-motion-model". Every older version is read by one upgrade step
// (motion_model_io.cpp: upgrade) into today's model; only the newest is written.
#include <string>

#include "emotune/core/errors.h"
#include "emotune/motion/motion_model.h"

namespace emotune::motion {

// Model files (YAML, format "emotune-motion-model", version 7: version 6 lacks the
// detail donors' own gains and the classes' hand speeds, version 5 the detail
// (its residuals in whole millimetres), version 4 the floor too,
// version 3 registered_poses too, version 2 tempo_held and keyframes_registered too,
// version 1 the tempo too; all still load) via core's model_io.
// save_motion_model replaces an existing file (atomically: save_model_file); throws
// FileError when it cannot be written, InvalidArgument for a vector or matrix holding a
// non-finite value. Thread safety: the file functions read or write only their own file.
void save_motion_model(const std::string& path, const MotionModel& model);
MotionModel load_motion_model(const std::string& path);  // ModelFormatError on bad files
// The same from the text of a model file; `name` names it in errors, and its extension
// picks the parser as for a file (core's parse_model_text). Throws ModelFormatError.
MotionModel parse_motion_model(const std::string& text, const std::string& name);

// The names of the model in `path`, read from the head of the file alone (not the model:
// the cost does not grow with the file). ModelFormatError for a head load_motion_model
// would refuse (format, version, the names); the rest is checked when the model is loaded.
struct MotionModelNames {
  std::string action, emotion, ranker_scope;
};
MotionModelNames read_motion_model_names(const std::string& path);

}  // namespace emotune::motion
