#pragma once
// Internal: portable uniform numbers. std::uniform_real_distribution is
// implementation-defined, and seeded results (pairs, initial weights) must be the same
// on every platform, so doubles are made from the generator's raw bits.
#include <random>

namespace emotune::detail {

// Uniform in [0, 1).
inline double unit_uniform(std::mt19937_64& rng) { return static_cast<double>(rng() >> 11) * 0x1.0p-53; }

}  // namespace emotune::detail
