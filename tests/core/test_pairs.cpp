#include "emotune/core/pairs.h"

#include <gtest/gtest.h>

#include <cmath>
#include <set>
#include <utility>

#include "emotune/core/types.h"

namespace emotune {
namespace {

std::set<std::pair<int, int>> as_set(const std::vector<RankPair>& pairs) {
  std::set<std::pair<int, int>> out;
  for (const auto& p : pairs) out.insert({p.higher, p.lower});
  return out;
}

TEST(Pairs, FromClassesAllPairsAreOrientedByLevel) {
  const std::vector<int> level = {0, 1, 2, 1, 0};
  const PairSet pairs = pairs_from_classes(level);
  // 5 samples: 10 candidate pairs, 2 similar (0-4, 1-3), 8 ordered.
  EXPECT_EQ(pairs.ordered.size(), 8u);
  EXPECT_EQ(pairs.similar.size(), 2u);
  for (const auto& p : pairs.ordered) EXPECT_GT(level[p.higher], level[p.lower]);
  for (const auto& p : pairs.similar) EXPECT_EQ(level[p.higher], level[p.lower]);
  EXPECT_EQ(as_set(pairs.similar), (std::set<std::pair<int, int>>{{0, 4}, {1, 3}}));
}

TEST(Pairs, NegativeLevelsAreLeftOut) {
  const PairSet pairs = pairs_from_classes({1, -1, 0, -3});
  ASSERT_EQ(pairs.ordered.size(), 1u);
  EXPECT_EQ(pairs.ordered[0], (RankPair{0, 2}));
  EXPECT_TRUE(pairs.similar.empty());
}

TEST(Pairs, ExcludingSimilarKeepsOrderedUnchanged) {
  std::vector<int> level(60);
  for (int i = 0; i < 60; ++i) level[i] = i % 4;
  PairSampling with, without;
  with.fraction = without.fraction = 0.3;
  without.include_similar = false;
  const PairSet a = pairs_from_classes(level, with), b = pairs_from_classes(level, without);
  EXPECT_TRUE(b.similar.empty());
  EXPECT_FALSE(a.similar.empty());
  EXPECT_EQ(a.ordered, b.ordered);
}

TEST(Pairs, FractionIsDeterministicForASeedAndChangesWithTheSeed) {
  std::vector<int> level(80);
  for (int i = 0; i < 80; ++i) level[i] = i % 4;
  const PairSet all = pairs_from_classes(level);
  PairSampling half;
  half.fraction = 0.5;
  half.seed = 7;
  const PairSet a = pairs_from_classes(level, half), b = pairs_from_classes(level, half);
  EXPECT_EQ(a.ordered, b.ordered);
  EXPECT_EQ(a.similar, b.similar);
  EXPECT_EQ(a.ordered.size(), (all.ordered.size() + 1) / 2);
  EXPECT_EQ(a.similar.size(), (all.similar.size() + 1) / 2);
  // A subset of all pairs, without repeats.
  const auto all_ordered = as_set(all.ordered);
  const auto kept = as_set(a.ordered);
  EXPECT_EQ(kept.size(), a.ordered.size());
  for (const auto& p : kept) EXPECT_TRUE(all_ordered.count(p));
  half.seed = 8;
  EXPECT_NE(pairs_from_classes(level, half).ordered, a.ordered);
}

TEST(Pairs, FractionSamplesUniformly) {
  // Each candidate pair is kept with probability `fraction`: over many seeds every
  // pair's keep rate is near it (checked on the first and the last candidates).
  std::vector<int> level(30);
  for (int i = 0; i < 30; ++i) level[i] = i % 3;
  const PairSet all = pairs_from_classes(level);
  const RankPair first = all.ordered.front(), last = all.ordered.back();
  PairSampling sampling;
  sampling.fraction = 0.25;
  int first_kept = 0, last_kept = 0;
  const int trials = 2000;
  for (int seed = 1; seed <= trials; ++seed) {
    sampling.seed = static_cast<std::uint64_t>(seed);
    const auto kept = as_set(pairs_from_classes(level, sampling).ordered);
    first_kept += kept.count({first.higher, first.lower}) ? 1 : 0;
    last_kept += kept.count({last.higher, last.lower}) ? 1 : 0;
  }
  EXPECT_NEAR(first_kept / double(trials), 0.25, 0.04);
  EXPECT_NEAR(last_kept / double(trials), 0.25, 0.04);
}

TEST(Pairs, CapLimitsEachKind) {
  std::vector<int> level(40);
  for (int i = 0; i < 40; ++i) level[i] = i % 2;
  PairSampling capped;
  capped.max_pairs = 25;
  const PairSet pairs = pairs_from_classes(level, capped);
  EXPECT_EQ(pairs.ordered.size(), 25u);
  EXPECT_EQ(pairs.similar.size(), 25u);
  capped.fraction = 0.01;  // fewer than the cap: the fraction decides
  EXPECT_EQ(pairs_from_classes(level, capped).ordered.size(), 4u);  // round(0.01 * 400)
}

TEST(Pairs, BadFractionIsRefused) {
  PairSampling bad;
  bad.fraction = 0.0;
  EXPECT_THROW(pairs_from_classes({0, 1}, bad), emotune::InvalidArgument);
  bad.fraction = 1.5;
  EXPECT_THROW(pairs_from_scores({0.0, 1.0}, 0.5, 0.1, bad), emotune::InvalidArgument);
}

TEST(Pairs, FromScoresUsesBothThresholds) {
  const std::vector<double> scores = {0.0, 0.05, 0.5, 1.0, std::nan("")};
  const PairSet pairs = pairs_from_scores(scores, 0.5, 0.1);
  // gaps: 0-1 0.05 similar; 0-2 0.5 ordered; 0-3 1.0 ordered; 1-2 0.45 neither;
  // 1-3 0.95 ordered; 2-3 0.5 ordered; anything with the NaN is left out.
  EXPECT_EQ(as_set(pairs.ordered), (std::set<std::pair<int, int>>{{2, 0}, {3, 0}, {3, 1}, {3, 2}}));
  EXPECT_EQ(as_set(pairs.similar), (std::set<std::pair<int, int>>{{0, 1}}));
  EXPECT_THROW(pairs_from_scores(scores, 0.1, 0.1), emotune::InvalidArgument);
  EXPECT_THROW(pairs_from_scores(scores, 0.0, -1.0), emotune::InvalidArgument);
}

TEST(Pairs, FromScoresSamplingIsDeterministic) {
  std::vector<double> scores(50);
  for (int i = 0; i < 50; ++i) scores[i] = std::sin(1.7 * i);
  const PairSet all = pairs_from_scores(scores, 0.8, 0.05);
  PairSampling sampling;
  sampling.fraction = 0.3;
  sampling.seed = 5;
  const PairSet a = pairs_from_scores(scores, 0.8, 0.05, sampling);
  const PairSet b = pairs_from_scores(scores, 0.8, 0.05, sampling);
  EXPECT_EQ(a.ordered, b.ordered);
  EXPECT_EQ(a.similar, b.similar);
  EXPECT_EQ(a.ordered.size(), static_cast<std::size_t>(std::llround(0.3 * all.ordered.size())));
  for (const auto& p : a.ordered) EXPECT_GE(scores[p.higher] - scores[p.lower], 0.8);
  for (const auto& p : a.similar) EXPECT_LE(std::abs(scores[p.higher] - scores[p.lower]), 0.05);
}

TEST(Pairs, FilterKeepsPairsInsideTheSubset) {
  const PairSet pairs = pairs_from_classes({0, 1, 2, 0});
  const PairSet even = filter_pairs(pairs, [](int i) { return i % 2 == 0; });
  EXPECT_EQ(as_set(even.ordered), (std::set<std::pair<int, int>>{{2, 0}}));
  EXPECT_TRUE(even.similar.empty());
}

}  // namespace
}  // namespace emotune
