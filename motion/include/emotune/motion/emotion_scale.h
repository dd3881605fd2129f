#pragma once
// The emotion models and the style labels they order, weakest first:
//   happiness: sad < normal < happy        (bandai1, BML sa < nu < ha)
//   anger:     normal < angry              (bandai1, BML nu < an)
//   energy:    exhausted < normal < active (bandai2-energy)
// Strength units of every model: 0 = the neutral class mean, 1 = the mean of the
// strongest class (both on the model's own action).
//
// Thread safety: the scales are constant for the life of the program; every function
// may be called from many threads at once.
#include <string>
#include <vector>

namespace emotune::motion {

struct EmotionScale {
  std::string name;                  // "happiness", "anger", "energy"
  std::vector<std::string> levels;   // style labels, weakest first
  std::string neutral;               // "normal"
  // Ordinal level of a style, -1 when the style is not on this scale.
  int level(const std::string& style) const;
  const std::string& strongest() const { return levels.back(); }
};

const std::vector<EmotionScale>& emotion_scales();
// nullptr for an unknown name; otherwise a pointer into emotion_scales().
const EmotionScale* find_emotion_scale(const std::string& name);

}  // namespace emotune::motion
