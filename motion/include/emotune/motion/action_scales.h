#pragma once
// Per-action scales of ranker inputs: a pooled ranker on inputs z-scored within each action
// learns how a take differs from its action's typical take, not how actions differ
// (RankerScaling::PerActionZScore, motion_model.h).
//
// Thread safety: ActionScales is a value; apply() is const and safe from many threads at
// once, fit() changes it (one thread, no concurrent apply()).
#include <map>
#include <string>
#include <utility>
#include <vector>

#include "emotune/core/errors.h"
#include "emotune/motion/motion.h"

namespace emotune::motion {

// Column means and (population) standard deviations of `rows`; the scale is 1 for a
// constant column (below 1e-12), so dividing by it is always safe.
std::pair<Vector, Vector> column_mean_and_scale(const Matrix& rows);

// Column mean and scale of ranker inputs, per action, from that action's rows (no labels
// used).
struct ActionScales {
  std::map<std::string, Vector> mean, scale;  // column_mean_and_scale of each action's rows
  // Learns every action of `rows` (actions[i] is the action of row i) not learnt yet;
  // actions learnt before keep their scales. requires: actions.size() == rows.rows().
  void fit(const Matrix& rows, const std::vector<std::string>& actions);
  // Rows z-scored by their action's mean and scale; throws InvalidArgument for an
  // action not learnt, std::out_of_range when `actions` is shorter than `rows`.
  Matrix apply(const Matrix& rows, const std::vector<std::string>& actions) const;
};

}  // namespace emotune::motion
