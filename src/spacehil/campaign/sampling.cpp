#include "spacehil/campaign/sampling.hpp"

#include <algorithm>
#include <array>
#include <numeric>
#include <stdexcept>

#include "spacehil/campaign/random.hpp"

namespace spacehil::campaign {
namespace {

struct JoeKuo {
  int d, s, a;
  std::array<std::uint32_t, 18> m;
};

// Dimensions 2..64 of new-joe-kuo-6.21201 (Joe and Kuo, 2008): d, s (degree of the primitive
// polynomial), a (its inner coefficients as bits), m_1..m_s (initial direction numbers).
constexpr JoeKuo kJoeKuo[] = {
    {2, 1, 0, {1}},
    {3, 2, 1, {1, 3}},
    {4, 3, 1, {1, 3, 1}},
    {5, 3, 2, {1, 1, 1}},
    {6, 4, 1, {1, 1, 3, 3}},
    {7, 4, 4, {1, 3, 5, 13}},
    {8, 5, 2, {1, 1, 5, 5, 17}},
    {9, 5, 4, {1, 1, 5, 5, 5}},
    {10, 5, 7, {1, 1, 7, 11, 19}},
    {11, 5, 11, {1, 1, 5, 1, 1}},
    {12, 5, 13, {1, 1, 1, 3, 11}},
    {13, 5, 14, {1, 3, 5, 5, 31}},
    {14, 6, 1, {1, 3, 3, 9, 7, 49}},
    {15, 6, 13, {1, 1, 1, 15, 21, 21}},
    {16, 6, 16, {1, 3, 1, 13, 27, 49}},
    {17, 6, 19, {1, 1, 1, 15, 7, 5}},
    {18, 6, 22, {1, 3, 1, 15, 13, 25}},
    {19, 6, 25, {1, 1, 5, 5, 19, 61}},
    {20, 7, 1, {1, 3, 7, 11, 23, 15, 103}},
    {21, 7, 4, {1, 3, 7, 13, 13, 15, 69}},
    {22, 7, 7, {1, 1, 3, 13, 7, 35, 63}},
    {23, 7, 8, {1, 3, 5, 9, 1, 25, 53}},
    {24, 7, 14, {1, 3, 1, 13, 9, 35, 107}},
    {25, 7, 19, {1, 3, 1, 5, 27, 61, 31}},
    {26, 7, 21, {1, 1, 5, 11, 19, 41, 61}},
    {27, 7, 28, {1, 3, 5, 3, 3, 13, 69}},
    {28, 7, 31, {1, 1, 7, 13, 1, 19, 1}},
    {29, 7, 32, {1, 3, 7, 5, 13, 19, 59}},
    {30, 7, 37, {1, 1, 3, 9, 25, 29, 41}},
    {31, 7, 41, {1, 3, 5, 13, 23, 1, 55}},
    {32, 7, 42, {1, 3, 7, 3, 13, 59, 17}},
    {33, 7, 50, {1, 3, 1, 3, 5, 53, 69}},
    {34, 7, 55, {1, 1, 5, 5, 23, 33, 13}},
    {35, 7, 56, {1, 1, 7, 7, 1, 61, 123}},
    {36, 7, 59, {1, 1, 7, 9, 13, 61, 49}},
    {37, 7, 62, {1, 3, 3, 5, 3, 55, 33}},
    {38, 8, 14, {1, 3, 1, 15, 31, 13, 49, 245}},
    {39, 8, 21, {1, 3, 5, 15, 31, 59, 63, 97}},
    {40, 8, 22, {1, 3, 1, 11, 11, 11, 77, 249}},
    {41, 8, 38, {1, 3, 1, 11, 27, 43, 71, 9}},
    {42, 8, 47, {1, 1, 7, 15, 21, 11, 81, 45}},
    {43, 8, 49, {1, 3, 7, 3, 25, 31, 65, 79}},
    {44, 8, 50, {1, 3, 1, 1, 19, 11, 3, 205}},
    {45, 8, 52, {1, 1, 5, 9, 19, 21, 29, 157}},
    {46, 8, 56, {1, 3, 7, 11, 1, 33, 89, 185}},
    {47, 8, 67, {1, 3, 3, 3, 15, 9, 79, 71}},
    {48, 8, 70, {1, 3, 7, 11, 15, 39, 119, 27}},
    {49, 8, 84, {1, 1, 3, 1, 11, 31, 97, 225}},
    {50, 8, 97, {1, 1, 1, 3, 23, 43, 57, 177}},
    {51, 8, 103, {1, 3, 7, 7, 17, 17, 37, 71}},
    {52, 8, 115, {1, 3, 1, 5, 27, 63, 123, 213}},
    {53, 8, 122, {1, 1, 3, 5, 11, 43, 53, 133}},
    {54, 9, 8, {1, 3, 5, 5, 29, 17, 47, 173, 479}},
    {55, 9, 13, {1, 3, 3, 11, 3, 1, 109, 9, 69}},
    {56, 9, 16, {1, 1, 1, 5, 17, 39, 23, 5, 343}},
    {57, 9, 22, {1, 3, 1, 5, 25, 15, 31, 103, 499}},
    {58, 9, 25, {1, 1, 1, 11, 11, 17, 63, 105, 183}},
    {59, 9, 44, {1, 1, 5, 11, 9, 29, 97, 231, 363}},
    {60, 9, 47, {1, 1, 5, 15, 19, 45, 41, 7, 383}},
    {61, 9, 52, {1, 3, 7, 7, 31, 19, 83, 137, 221}},
    {62, 9, 55, {1, 1, 1, 3, 23, 15, 111, 223, 83}},
    {63, 9, 59, {1, 1, 5, 13, 31, 15, 55, 25, 161}},
    {64, 9, 62, {1, 1, 3, 13, 25, 47, 39, 87, 257}},
};
static_assert(sizeof(kJoeKuo) / sizeof(kJoeKuo[0]) == kSobolMaxDimensions - 1);

constexpr int kBits = 32;
using Directions = std::array<std::array<std::uint32_t, kBits>, kSobolMaxDimensions>;

// V[d][k] = v_{k+1} * 2^32 (Joe and Kuo's recurrence; Bratley and Fox, ACM TOMS 14 (1988) 88).
Directions make_directions() {
  Directions V{};
  for (int k = 0; k < kBits; ++k) V[0][static_cast<std::size_t>(k)] = 1u << (kBits - 1 - k);
  for (int j = 1; j < kSobolMaxDimensions; ++j) {
    const JoeKuo& jk = kJoeKuo[j - 1];
    auto& v = V[static_cast<std::size_t>(j)];
    const int s = jk.s;
    for (int k = 0; k < kBits && k < s; ++k)
      v[static_cast<std::size_t>(k)] = jk.m[static_cast<std::size_t>(k)] << (kBits - 1 - k);
    for (int k = s; k < kBits; ++k) {
      std::uint32_t x = v[static_cast<std::size_t>(k - s)] ^ (v[static_cast<std::size_t>(k - s)] >> s);
      for (int i = 1; i < s; ++i)
        if ((static_cast<unsigned>(jk.a) >> (s - 1 - i)) & 1u) x ^= v[static_cast<std::size_t>(k - i)];
      v[static_cast<std::size_t>(k)] = x;
    }
  }
  return V;
}

const Directions& directions() {
  static const Directions V = make_directions();
  return V;
}

}  // namespace

const char* to_string(SamplingMethod m) {
  switch (m) {
    case SamplingMethod::Random: return "random";
    case SamplingMethod::LatinHypercube: return "latin_hypercube";
    case SamplingMethod::Sobol: return "sobol";
    case SamplingMethod::Grid: return "grid";
    case SamplingMethod::Saltelli: return "saltelli";
  }
  return "?";
}

double sobol_point(std::uint64_t index, int dimension) {
  if (dimension < 0 || dimension >= kSobolMaxDimensions)
    throw std::invalid_argument("Sobol dimension out of range");
  if (index >= (1ULL << kBits)) throw std::invalid_argument("Sobol index beyond 2^32");
  const auto& v = directions()[static_cast<std::size_t>(dimension)];
  // The point of Gray-code order: XOR of the direction numbers of gray(index)'s bits.
  const std::uint64_t g = index ^ (index >> 1);
  std::uint32_t x = 0;
  for (int k = 0; k < kBits; ++k)
    if ((g >> k) & 1u) x ^= v[static_cast<std::size_t>(k)];
  return static_cast<double>(x) * 0x1.0p-32;
}

Design::Design(SamplingMethod method, std::uint64_t seed, std::uint64_t runs, int dimensions,
               std::vector<int> levels, std::vector<int> factor_of_dimension)
    : method_(method), seed_(seed), runs_(runs), dims_(dimensions), levels_(std::move(levels)),
      factor_(std::move(factor_of_dimension)) {
  if (method_ == SamplingMethod::Saltelli) {
    if (2 * dims_ > kSobolMaxDimensions)
      throw std::invalid_argument("Saltelli sampling takes its two matrices from one Sobol sequence of twice the "
                                  "dimensions: at most " + std::to_string(kSobolMaxDimensions / 2) +
                                  " dimensions, the campaign has " + std::to_string(dims_));
    if (factor_.empty()) {
      factor_.resize(static_cast<std::size_t>(dims_));
      std::iota(factor_.begin(), factor_.end(), 0);
    }
    if (static_cast<int>(factor_.size()) != dims_) throw std::invalid_argument("saltelli: one factor per dimension");
    for (int f : factor_) {
      if (f < 0 || f > factors_) throw std::invalid_argument("saltelli: factors must be numbered 0, 1, ... in order");
      factors_ = std::max(factors_, f + 1);
    }
    if (dims_ == 0) throw std::invalid_argument("saltelli sampling needs at least one dispersion");
    if (runs_ == 0) throw std::invalid_argument("saltelli: at least one base sample");
    base_samples_ = runs_;
    runs_ = base_samples_ * static_cast<std::uint64_t>(factors_ + 2);
  }
  if (method_ == SamplingMethod::Sobol && dims_ > kSobolMaxDimensions)
    throw std::invalid_argument("Sobol sampling supports up to " + std::to_string(kSobolMaxDimensions) +
                                " dimensions, the campaign has " + std::to_string(dims_));
  if (method_ == SamplingMethod::Grid) {
    if (static_cast<int>(levels_.size()) != dims_) throw std::invalid_argument("grid: one level count per dimension");
    runs_ = 1;
    for (int l : levels_) {
      if (l < 1) throw std::invalid_argument("grid: levels must be >= 1");
      if (runs_ > (1ULL << 40) / static_cast<std::uint64_t>(l)) throw std::invalid_argument("grid: too many runs");
      runs_ *= static_cast<std::uint64_t>(l);
    }
  }
  if (method_ == SamplingMethod::LatinHypercube) {
    if (runs_ > 0xFFFFFFFFULL) throw std::invalid_argument("Latin hypercube: at most 2^32 - 1 runs");
    permutation_.resize(static_cast<std::size_t>(dims_));
    for (int d = 0; d < dims_; ++d) {
      auto& p = permutation_[static_cast<std::size_t>(d)];
      p.resize(runs_);
      std::iota(p.begin(), p.end(), 0u);
      // Fisher-Yates with counter-based draws: the permutation depends on (seed, d) only.
      for (std::uint64_t i = runs_; i > 1; --i) {
        const std::uint64_t r = counter_bits(seed_, 2, i, static_cast<std::uint64_t>(d));
        const std::uint64_t j = r % i;  // bias < i / 2^64: none that a test could see
        std::swap(p[i - 1], p[j]);
      }
    }
  }
}

void Design::point(std::uint64_t run, double* u) const {
  switch (method_) {
    case SamplingMethod::Random:
      for (int d = 0; d < dims_; ++d) u[d] = open_unit(counter_bits(seed_, 0, run, static_cast<std::uint64_t>(d)));
      return;
    case SamplingMethod::LatinHypercube:
      for (int d = 0; d < dims_; ++d) {
        const double jitter = open_unit(counter_bits(seed_, 1, run, static_cast<std::uint64_t>(d)));
        u[d] = (static_cast<double>(permutation_[static_cast<std::size_t>(d)][run]) + jitter) /
               static_cast<double>(runs_);
      }
      return;
    case SamplingMethod::Sobol:
      for (int d = 0; d < dims_; ++d) u[d] = sobol_point(run + 1, d);
      return;
    case SamplingMethod::Grid: {
      std::uint64_t r = run;
      for (int d = 0; d < dims_; ++d) {
        const auto l = static_cast<std::uint64_t>(levels_[static_cast<std::size_t>(d)]);
        u[d] = (static_cast<double>(r % l) + 0.5) / static_cast<double>(l);
        r /= l;
      }
      return;
    }
    case SamplingMethod::Saltelli: {
      const std::uint64_t block = static_cast<std::uint64_t>(factors_ + 2), j = run / block;
      const int k = static_cast<int>(run % block);
      for (int d = 0; d < dims_; ++d) {
        const bool from_b = k == 1 || (k >= 2 && factor_[static_cast<std::size_t>(d)] == k - 2);
        u[d] = sobol_point(j + 1, from_b ? dims_ + d : d);
      }
      return;
    }
  }
}

}  // namespace spacehil::campaign
