#pragma once
// Where each run's point u in (0, 1)^D comes from: plain random draws, a Latin hypercube, a
// Sobol sequence or a grid. Every point is a function of (campaign seed, run index) alone.
#include <cstdint>
#include <string>
#include <vector>

namespace spacehil::campaign {

enum class SamplingMethod { Random, LatinHypercube, Sobol, Grid };
const char* to_string(SamplingMethod m);

// Sobol's sequence in Joe and Kuo's construction: dimension 1 is van der Corput's, dimensions
// 2..kSobolMaxDimensions take the primitive polynomials and initial direction numbers of
// S. Joe, F. Y. Kuo, "Constructing Sobol sequences with better two-dimensional projections",
// SIAM J. Sci. Comput. 30 (2008) 2635-2654, file new-joe-kuo-6.21201 (sobol.cpp's Gray-code
// order, 32 bits). Point 0 is the origin.
inline constexpr int kSobolMaxDimensions = 64;
double sobol_point(std::uint64_t index, int dimension);  // dimension 0-based

class Design {
 public:
  // runs: the campaign's run count (Latin hypercube strata; a grid's is the product of its
  // levels). levels: one per dimension, grid only. Throws std::invalid_argument for a Sobol
  // design of more than kSobolMaxDimensions dimensions or a grid without levels.
  Design(SamplingMethod method, std::uint64_t seed, std::uint64_t runs, int dimensions,
         std::vector<int> levels = {});
  SamplingMethod method() const { return method_; }
  std::uint64_t runs() const { return runs_; }
  int dimensions() const { return dims_; }
  // u[0..dimensions()), each strictly inside (0, 1):
  //  Random: counter_bits(seed, 0, run, d);
  //  LatinHypercube: (pi_d(run) + jitter) / runs, pi_d a permutation of 0..runs-1 per dimension;
  //  Sobol: sobol_point(run + 1, d) (the origin skipped);
  //  Grid: (k_d + 0.5) / levels_d, k the run's mixed-radix digits, dimension 0 fastest.
  void point(std::uint64_t run, double* u) const;

 private:
  SamplingMethod method_;
  std::uint64_t seed_, runs_;
  int dims_;
  std::vector<int> levels_;
  std::vector<std::vector<std::uint32_t>> permutation_;  // Latin hypercube
};

}  // namespace spacehil::campaign
