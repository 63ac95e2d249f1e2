#pragma once
// Counter-based random numbers for campaigns: every value is a pure function of (campaign seed,
// run index, dimension), so a run's seed and its dispersed inputs do not depend on how many
// workers there are or in which order they finish.
#include <cstdint>

namespace spacehil::campaign {

// SplitMix64's output function (Steele, Lea, Flood, "Fast splittable pseudorandom number
// generators", OOPSLA 2014; the constants of Vigna's reference splitmix64.c).
constexpr std::uint64_t splitmix64_mix(std::uint64_t z) {
  z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ULL;
  z = (z ^ (z >> 27)) * 0x94D049BB133111EBULL;
  return z ^ (z >> 31);
}
inline constexpr std::uint64_t kGolden = 0x9E3779B97F4A7C15ULL;  // SplitMix64's increment

// Run `index`'s scenario seed: the (index + 1)-th output of a SplitMix64 generator seeded with
// the campaign seed, cut to 53 bits so that it is exact wherever it lands as a double (HDF5
// attributes, CSV readers, MATLAB).
constexpr std::uint64_t run_seed(std::uint64_t campaign_seed, std::uint64_t index) {
  return splitmix64_mix(campaign_seed + (index + 1) * kGolden) & ((1ULL << 53) - 1);
}

// 64 random bits for (stream, index, dimension); streams keep the plain-random draws, the Latin
// hypercube jitter and its permutations apart.
constexpr std::uint64_t counter_bits(std::uint64_t seed, std::uint64_t stream, std::uint64_t index,
                                     std::uint64_t dim) {
  std::uint64_t h = splitmix64_mix(seed ^ (stream * 0xD1B54A32D192ED03ULL));
  h = splitmix64_mix(h + (index + 1) * kGolden);
  return splitmix64_mix(h + (dim + 1) * 0xA24BAED4963EE407ULL);
}

// A double strictly inside (0, 1): the top 53 bits, centred in their interval.
constexpr double open_unit(std::uint64_t bits) {
  return (static_cast<double>(bits >> 11) + 0.5) * 0x1.0p-53;
}

}  // namespace spacehil::campaign
