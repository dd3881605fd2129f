#pragma once
// The models directory as the front ends use it (CLI `synth`, the Studio's Motion tab):
// list the (action, emotion) models, synthesize a motion at a strength, export it.
//
//   auto lib = MotionLibrary::load(MotionLibrary::default_directory(argv0));
//   for (const auto& m : lib.models()) ...                 // action, emotion, ranker scope
//   Motion mo = lib.synthesize("walk", "energy", 0.7);     // frames x 3J, source units
//   mo.skeleton.parents(); mo.frame_rate; mo.metres_per_unit;
//   save_motion("walk.bvh", mo);                           // or .csv (motion.h)
#include <string>
#include <vector>

#include "emotune/core/errors.h"
#include "emotune/motion/motion.h"
#include "emotune/motion/motion_model.h"

namespace emotune::motion {

struct MotionModelInfo {
  std::string action, emotion;
  std::string ranker_scope;  // "per-action" or "pooled"
  std::string file;
};

class MotionLibrary {
 public:
  // Every *.yml model file in `directory`. Throws std::runtime_error when the
  // directory is missing or holds no model, ModelFormatError for a bad file.
  static MotionLibrary load(const std::string& directory);

  // Where the shipped models are: $EMOTUNE_MOTION_MODELS, else
  // <exe dir>/../share/emotune/motion (installed), <exe dir>/../../resources/motion
  // (build tree), else the source tree's resources/motion. `executable` may be argv[0]
  // or empty. Returns the first existing directory, or the source-tree path.
  static std::string default_directory(const std::string& executable);

  const std::vector<MotionModelInfo>& models() const { return infos_; }
  std::vector<std::string> actions() const;                 // sorted, unique
  std::vector<std::string> emotions(const std::string& action) const;
  bool has(const std::string& action, const std::string& emotion) const;
  // Throws InvalidArgument naming the available choices when absent.
  const MotionModel& model(const std::string& action, const std::string& emotion) const;

  // model(action, emotion).synthesize(strength); throws std::out_of_range outside
  // [kMinStrength, kMaxStrength].
  Motion synthesize(const std::string& action, const std::string& emotion, double strength) const;

 private:
  std::vector<MotionModelInfo> infos_;
  std::vector<MotionModel> models_;
};

}  // namespace emotune::motion
