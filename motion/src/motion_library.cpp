#include "emotune/motion/motion_library.h"
#include "emotune/motion/motion_model_io.h"

#include "emotune/core/resources.h"

#include <algorithm>
#include <cstdlib>
#include <filesystem>
#include <mutex>
#include <set>
#include <stdexcept>

namespace emotune::motion {

namespace fs = std::filesystem;

struct MotionLibrary::Slot {
  std::mutex mutex;
  std::unique_ptr<const MotionModel> model;
};

MotionLibrary MotionLibrary::load(const std::string& directory) {
  if (directory.empty())
    throw std::runtime_error("no motion model directory found (use --models DIR, $EMOTUNE_MOTION_MODELS or "
                             "$EMOTUNE_RESOURCES; `emotune train-motion` makes one)");
  std::error_code ec;
  if (!fs::is_directory(directory, ec))
    throw std::runtime_error(directory + ": motion model directory not found (use --models DIR or "
                             "$EMOTUNE_MOTION_MODELS; `emotune train-motion` makes one)");
  std::vector<std::string> files;
  for (const auto& entry : fs::directory_iterator(directory))
    if (entry.is_regular_file() && entry.path().extension() == ".yml") files.push_back(entry.path().string());
  std::sort(files.begin(), files.end());
  MotionLibrary library;
  for (const auto& file : files) {
    try {
      MotionModelNames names = read_motion_model_names(file);
      library.infos_.push_back({std::move(names.action), std::move(names.emotion), std::move(names.ranker_scope), file});
      library.slots_.push_back(std::make_shared<Slot>());
    } catch (const std::exception& e) {
      library.unreadable_.push_back({file, e.what()});
    }
  }
  if (library.infos_.empty()) {
    std::string why;
    for (const auto& u : library.unreadable_) why += "; " + u.error;
    throw std::runtime_error(directory + ": holds no motion model (*.yml)" + why);
  }
  return library;
}

std::string MotionLibrary::default_directory() { return shipped_resource("motion", "EMOTUNE_MOTION_MODELS").string(); }

std::vector<std::string> MotionLibrary::actions() const {
  std::set<std::string> names;
  for (const auto& i : infos_) names.insert(i.action);
  return {names.begin(), names.end()};
}

std::vector<std::string> MotionLibrary::emotions(const std::string& action) const {
  std::set<std::string> names;
  for (const auto& i : infos_)
    if (i.action == action) names.insert(i.emotion);
  return {names.begin(), names.end()};
}

bool MotionLibrary::has(const std::string& action, const std::string& emotion) const {
  for (const auto& i : infos_)
    if (i.action == action && i.emotion == emotion) return true;
  return false;
}

const MotionModel& MotionLibrary::model(const std::string& action, const std::string& emotion) const {
  for (std::size_t k = 0; k < infos_.size(); ++k) {
    if (infos_[k].action != action || infos_[k].emotion != emotion) continue;
    Slot& slot = *slots_[k];
    const std::lock_guard<std::mutex> lock(slot.mutex);
    if (!slot.model) slot.model = std::make_unique<const MotionModel>(load_motion_model(infos_[k].file));
    return *slot.model;
  }
  std::string choices;
  for (const auto& i : infos_) choices += (choices.empty() ? "" : ", ") + i.action + "/" + i.emotion;
  for (const auto& u : unreadable_) choices += "; unreadable: " + u.error;
  throw InvalidArgument("no motion model for action '" + action + "' and emotion '" + emotion +
                              "'; available: " + choices);
}

Motion MotionLibrary::synthesize(const std::string& action, const std::string& emotion, double strength) const {
  return model(action, emotion).synthesize(strength);
}

}  // namespace emotune::motion
