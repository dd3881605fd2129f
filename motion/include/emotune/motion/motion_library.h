#pragma once
// The models directory as the front ends use it (CLI `synth`, the Studio's Motion tab):
// list the (action, emotion) models, synthesize a motion at a strength, export it.
//
//   auto lib = MotionLibrary::load(MotionLibrary::default_directory());
//   for (const auto& m : lib.models()) ...                 // action, emotion, ranker scope
//   Motion mo = lib.synthesize("walk", "energy", 0.7);     // frames x 3J, source units
//   mo.skeleton.parents(); mo.frame_rate; mo.metres_per_unit;
//   save_motion("walk.bvh", mo);                           // or .csv (motion.h)
#include <memory>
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

// A *.yml file of the directory whose head is not a motion model's.
struct UnreadableMotionModel {
  std::string file, error;
};

// Thread safety: const members are safe to call from many threads at once (the first
// model() of a model reads it under a lock). Copies share the models read.
class MotionLibrary {
 public:
  // Every *.yml model file in `directory`, of which only the names are read now (the head
  // of each file, read_motion_model_names); each model is read from its file the first
  // time it is asked for, so a bad file stops only what needs it, and a file whose head is
  // bad is left out and listed in unreadable(). Throws std::runtime_error when the
  // directory is missing or holds no readable model (naming the unreadable files).
  static MotionLibrary load(const std::string& directory);

  // Where the shipped models are: $EMOTUNE_MOTION_MODELS when set, else motion/ in the
  // resources folder (the one lookup of emotune/core/resources.h); empty when neither.
  // load("") throws a std::runtime_error that says where models are looked for. Reads
  // the environment and the file system; safe from any thread.
  static std::string default_directory();

  const std::vector<MotionModelInfo>& models() const { return infos_; }  // sorted by file
  const std::vector<UnreadableMotionModel>& unreadable() const { return unreadable_; }
  std::vector<std::string> actions() const;                 // sorted, unique
  std::vector<std::string> emotions(const std::string& action) const;
  bool has(const std::string& action, const std::string& emotion) const;
  // The model (the first file by name, when two hold the same action and emotion), read
  // from its file on the first call. Throws InvalidArgument naming the available
  // choices when absent, ModelFormatError (on every call) when its file is bad.
  const MotionModel& model(const std::string& action, const std::string& emotion) const;

  // model(action, emotion).synthesize(strength); throws std::out_of_range outside
  // [kMinStrength, kMaxStrength].
  Motion synthesize(const std::string& action, const std::string& emotion, double strength) const;

 private:
  struct Slot;  // one model, read on first use
  std::vector<MotionModelInfo> infos_;
  std::vector<std::shared_ptr<Slot>> slots_;  // same order as infos_
  std::vector<UnreadableMotionModel> unreadable_;
};

}  // namespace emotune::motion
