#include "emotune/motion/emotion_scale.h"

#include <algorithm>

namespace emotune::motion {

int EmotionScale::level(const std::string& style) const {
  const auto it = std::find(levels.begin(), levels.end(), style);
  return it == levels.end() ? -1 : static_cast<int>(it - levels.begin());
}

const std::vector<EmotionScale>& emotion_scales() {
  static const std::vector<EmotionScale> scales = {
      {"happiness", {"sad", "normal", "happy"}, "normal"},
      {"anger", {"normal", "angry"}, "normal"},
      {"energy", {"exhausted", "normal", "active"}, "normal"},
  };
  return scales;
}

const EmotionScale* find_emotion_scale(const std::string& name) {
  for (const auto& s : emotion_scales())
    if (s.name == name) return &s;
  return nullptr;
}

}  // namespace emotune::motion
