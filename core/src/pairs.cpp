#include "emotune/core/pairs.h"

#include <cmath>
#include <string>

#include "emotune/core/types.h"
#include "unit_uniform.h"

namespace emotune {
namespace {

using detail::unit_uniform;

// Knuth's selection sampling (Algorithm S): streams over `total` candidates and keeps
// exactly `wanted` of them, each subset equally likely, without storing the candidates.
class SelectionSampler {
 public:
  SelectionSampler(std::size_t total, std::size_t wanted, std::uint64_t seed)
      : remaining_(total), wanted_(wanted), rng_(seed) {}
  bool take() {
    if (wanted_ == 0) return false;
    const bool keep = wanted_ >= remaining_ ||
                      unit_uniform(rng_) * static_cast<double>(remaining_) < static_cast<double>(wanted_);
    --remaining_;
    if (keep) --wanted_;
    return keep;
  }

 private:
  std::size_t remaining_, wanted_;
  std::mt19937_64 rng_;
};

// How many of `total` candidates a PairSampling keeps: round(fraction * total), at least
// one when there are candidates, then capped by max_pairs.
std::size_t kept_count(std::size_t total, const PairSampling& sampling) {
  if (total == 0) return 0;
  auto k = static_cast<std::size_t>(std::llround(sampling.fraction * static_cast<double>(total)));
  if (k == 0) k = 1;
  if (k > total) k = total;
  if (sampling.max_pairs > 0 && k > sampling.max_pairs) k = sampling.max_pairs;
  return k;
}

void check_sampling(const PairSampling& sampling) {
  if (!(sampling.fraction > 0.0 && sampling.fraction <= 1.0))
    throw InvalidArgument("pair sampling: fraction must be in (0, 1], got " +
                          std::to_string(sampling.fraction));
}

enum class Relation { None, Ordered, Similar };

// Shared driver: relation(i, j, &i_higher) classifies the candidate pair i < j.
// Two passes over the candidates (count, then select) keep memory at O(kept pairs).
template <class Classify>
PairSet sample_pairs(int n, const PairSampling& sampling, Classify relation) {
  std::size_t ordered_total = 0, similar_total = 0;
  bool i_higher = false;
  for (int i = 0; i < n; ++i)
    for (int j = i + 1; j < n; ++j) {
      const Relation r = relation(i, j, &i_higher);
      if (r == Relation::Ordered) ++ordered_total;
      if (r == Relation::Similar) ++similar_total;
    }
  if (!sampling.include_similar) similar_total = 0;

  PairSet out;
  const std::size_t ordered_kept = kept_count(ordered_total, sampling);
  const std::size_t similar_kept = kept_count(similar_total, sampling);
  out.ordered.reserve(ordered_kept);
  out.similar.reserve(similar_kept);
  // Distinct streams for the two kinds, so adding similar pairs never changes the ordered ones.
  SelectionSampler pick_ordered(ordered_total, ordered_kept, sampling.seed);
  SelectionSampler pick_similar(similar_total, similar_kept, sampling.seed ^ 0x9E3779B97F4A7C15ull);
  for (int i = 0; i < n; ++i)
    for (int j = i + 1; j < n; ++j) {
      const Relation r = relation(i, j, &i_higher);
      if (r == Relation::Ordered && pick_ordered.take())
        out.ordered.push_back(i_higher ? RankPair{i, j} : RankPair{j, i});
      else if (r == Relation::Similar && sampling.include_similar && pick_similar.take())
        out.similar.push_back(RankPair{i, j});
    }
  return out;
}

}  // namespace

PairSet pairs_from_classes(const std::vector<int>& class_level, const PairSampling& sampling) {
  check_sampling(sampling);
  return sample_pairs(static_cast<int>(class_level.size()), sampling,
                      [&](int i, int j, bool* i_higher) {
                        const int a = class_level[i], b = class_level[j];
                        if (a < 0 || b < 0) return Relation::None;
                        if (a == b) return Relation::Similar;
                        *i_higher = a > b;
                        return Relation::Ordered;
                      });
}

PairSet pairs_from_scores(const std::vector<double>& scores, double t_ordered, double t_similar,
                          const PairSampling& sampling) {
  check_sampling(sampling);
  if (!(t_ordered > 0.0))
    throw InvalidArgument("pairs_from_scores: t_ordered must be positive, got " +
                          std::to_string(t_ordered));
  if (!(t_similar < t_ordered))
    throw InvalidArgument("pairs_from_scores: t_similar (" + std::to_string(t_similar) +
                          ") must be below t_ordered (" + std::to_string(t_ordered) + ")");
  return sample_pairs(static_cast<int>(scores.size()), sampling,
                      [&](int i, int j, bool* i_higher) {
                        const double a = scores[i], b = scores[j];
                        if (!std::isfinite(a) || !std::isfinite(b)) return Relation::None;
                        const double gap = std::abs(a - b);
                        if (gap >= t_ordered) {
                          *i_higher = a > b;
                          return Relation::Ordered;
                        }
                        return gap <= t_similar ? Relation::Similar : Relation::None;
                      });
}

}  // namespace emotune
