#pragma once
// Where each run's point u in (0, 1)^D comes from: plain random draws, a Latin hypercube, a
// Sobol sequence, a grid, or Saltelli's design for variance-based indices. Every point is a
// function of (campaign seed, run index) alone.
#include <cstdint>
#include <string>
#include <vector>

namespace spacehil::campaign {

enum class SamplingMethod { Random, LatinHypercube, Sobol, Grid, Saltelli };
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
  // levels; Saltelli: the number N of base samples, and the design has N (F + 2) runs).
  // levels: one per dimension, grid only. factor_of_dimension: Saltelli only, the factor each
  // dimension belongs to (0..F-1; a correlated vector's dimensions share one factor, since its
  // components cannot be swapped apart); empty: one factor per dimension. Throws
  // std::invalid_argument for a Sobol design of more than kSobolMaxDimensions dimensions, a
  // Saltelli design of more than half as many, or a grid without levels.
  Design(SamplingMethod method, std::uint64_t seed, std::uint64_t runs, int dimensions,
         std::vector<int> levels = {}, std::vector<int> factor_of_dimension = {});
  SamplingMethod method() const { return method_; }
  std::uint64_t runs() const { return runs_; }
  int dimensions() const { return dims_; }
  // u[0..dimensions()), each strictly inside (0, 1):
  //  Random: counter_bits(seed, 0, run, d);
  //  LatinHypercube: (pi_d(run) + jitter) / runs, pi_d a permutation of 0..runs-1 per dimension;
  //  Sobol: sobol_point(run + 1, d) (the origin skipped);
  //  Grid: (k_d + 0.5) / levels_d, k the run's mixed-radix digits, dimension 0 fastest;
  //  Saltelli: run = j (F + 2) + k for base sample j, with A_j = the first D coordinates and
  //  B_j the next D of sobol_point(j + 1, .) in 2 D dimensions; k = 0: A_j, k = 1: B_j,
  //  k = 2 + i: A_j with factor i's coordinates taken from B_j (A. Saltelli et al., "Variance
  //  based sensitivity analysis of model output. Design and estimator for the total
  //  sensitivity index", Comput. Phys. Commun. 181 (2010) 259-270, section 3).
  void point(std::uint64_t run, double* u) const;
  int factors() const { return factors_; }                      // Saltelli: F
  std::uint64_t base_samples() const { return base_samples_; }  // Saltelli: N

 private:
  SamplingMethod method_;
  std::uint64_t seed_, runs_;
  int dims_;
  std::vector<int> levels_;
  std::vector<std::vector<std::uint32_t>> permutation_;  // Latin hypercube
  std::vector<int> factor_;  // Saltelli: factor of each dimension
  int factors_ = 0;
  std::uint64_t base_samples_ = 0;
};

}  // namespace spacehil::campaign
