#pragma once
// Pair construction for relative-attribute learning (Parikh & Grauman 2011).
//
// Thread safety: plain values, cheap to copy; the functions are pure and may be called
// from many threads at once.
#include <cstddef>
#include <cstdint>
#include <vector>

namespace emotune {

// Indices into a sample list. For an ordered pair, sample `higher` shows more of the
// attribute than sample `lower`; for a similar pair the order carries no meaning.
struct RankPair {
  int higher = 0;
  int lower = 0;
  friend bool operator==(const RankPair& a, const RankPair& b) {
    return a.higher == b.higher && a.lower == b.lower;
  }
};

struct PairSet {
  std::vector<RankPair> ordered;
  std::vector<RankPair> similar;
  std::size_t size() const { return ordered.size() + similar.size(); }
};

// Which of all candidate pairs are kept. `fraction` in (0, 1] keeps that share of
// each kind (ordered, similar), rounded and at least one when there are candidates,
// chosen uniformly with `seed`; `max_pairs` > 0 then caps each kind. The same inputs and
// options always give the same pairs, and the ordered pairs do not depend on
// `include_similar`.
struct PairSampling {
  double fraction = 1.0;
  std::size_t max_pairs = 0;
  std::uint64_t seed = 1;
  bool include_similar = true;
};

// class_level[i] is the ordinal class of sample i (e.g. Sad = 0, Neutral = 1, Happy = 2);
// a negative level marks a sample to leave out. Samples of different levels form an
// ordered pair (higher level = higher), samples of one level a similar pair.
// ensures: indices in [0, class_level.size()); similar pairs have higher < lower; pairs
// come in increasing (i, j) order.
// throws: InvalidArgument if sampling.fraction is outside (0, 1].
PairSet pairs_from_classes(const std::vector<int>& class_level, const PairSampling& sampling = {});

// Real-valued attribute scores: |s_i - s_j| >= t_ordered gives an ordered pair,
// |s_i - s_j| <= t_similar a similar pair, anything between is left out.
// Non-finite scores are left out. Pairs are numbered and ordered as pairs_from_classes.
// requires: 0 < t_ordered and t_similar < t_ordered.
// throws: InvalidArgument when a requirement or sampling.fraction in (0, 1] fails.
PairSet pairs_from_scores(const std::vector<double>& scores, double t_ordered, double t_similar,
                          const PairSampling& sampling = {});

// Keeps only pairs whose both samples satisfy keep(index), in their order, renumbering
// nothing. Throws what `keep` throws.
template <class Pred>
PairSet filter_pairs(const PairSet& pairs, Pred keep) {
  PairSet out;
  for (const auto& p : pairs.ordered)
    if (keep(p.higher) && keep(p.lower)) out.ordered.push_back(p);
  for (const auto& p : pairs.similar)
    if (keep(p.higher) && keep(p.lower)) out.similar.push_back(p);
  return out;
}

}  // namespace emotune
