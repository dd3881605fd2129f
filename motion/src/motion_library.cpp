#include "emotune/motion/motion_library.h"

#include <algorithm>
#include <cstdlib>
#include <filesystem>
#include <set>
#include <stdexcept>

namespace emotune::motion {

namespace fs = std::filesystem;

MotionLibrary MotionLibrary::load(const std::string& directory) {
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
    MotionModel model = load_motion_model(file);
    library.infos_.push_back({model.action, model.emotion, model.ranker_scope, file});
    library.models_.push_back(std::move(model));
  }
  if (library.models_.empty()) throw std::runtime_error(directory + ": holds no motion model (*.yml)");
  return library;
}

std::string MotionLibrary::default_directory(const std::string& executable) {
  if (const char* env = std::getenv("EMOTUNE_MOTION_MODELS"); env && *env) return env;
  std::vector<fs::path> candidates;
  if (!executable.empty()) {
    std::error_code ec;
    fs::path exe = fs::canonical(executable, ec);
    if (ec) exe = fs::absolute(executable, ec);
    const fs::path dir = exe.parent_path();
    candidates.push_back(dir / ".." / "share" / "emotune" / "motion");
    candidates.push_back(dir / ".." / ".." / "resources" / "motion");
  }
  candidates.push_back(fs::path(EMOTUNE_MOTION_SOURCE_MODELS));
  for (const auto& c : candidates) {
    std::error_code ec;
    if (fs::is_directory(c, ec)) return fs::weakly_canonical(c, ec).string();
  }
  return candidates.back().string();
}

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
  for (std::size_t k = 0; k < infos_.size(); ++k)
    if (infos_[k].action == action && infos_[k].emotion == emotion) return models_[k];
  std::string choices;
  for (const auto& i : infos_) choices += (choices.empty() ? "" : ", ") + i.action + "/" + i.emotion;
  throw InvalidArgument("no motion model for action '" + action + "' and emotion '" + emotion +
                              "'; available: " + choices);
}

Motion MotionLibrary::synthesize(const std::string& action, const std::string& emotion, double strength) const {
  return model(action, emotion).synthesize(strength);
}

}  // namespace emotune::motion
