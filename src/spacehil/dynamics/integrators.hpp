#pragma once
// Explicit Runge-Kutta integrators over a fixed-capacity state vector: the fixed-step
// Bogacki-Shampine 3 (the paper's solver, Simulink "ode3", section 4.2), classic RK4 ("ode4"),
// and the adaptive Dormand-Prince 5(4) ("ode45") with standard step-size control.
//
// The right-hand side is any callable  f(double t, const StateVector& x, StateVector& dxdt);
// dxdt arrives already sized like x. The optional projection hook  project(double t,
// StateVector& x)  runs after every accepted step (e.g. to renormalise a quaternion).
//
// Every integrator owns its stages (inline storage): a step never touches the heap, and no
// function here throws. Failures come back as an IntegratorStatus; the state is then left at the
// last good (accepted) value.
#include <Eigen/Core>
#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <optional>
#include <string_view>
#include <type_traits>
#include <utility>

#include "spacehil/model/types.hpp"

namespace spacehil {

// Largest state: the free-floating system, [r_s(3); q(4); theta(n); v_s(3); omega_s(3);
// dtheta(n)].
inline constexpr int kMaxState = 13 + 2 * kMaxJoints;
using StateVector = Eigen::Matrix<double, Eigen::Dynamic, 1, Eigen::ColMajor, kMaxState, 1>;

enum class IntegratorStatus {
  Ok,
  InvalidArgument,   // h <= 0, t1 < t0, non-finite times or options, empty state
  NonFinite,         // the derivative or the new state has a NaN/Inf (and shrinking h did not help)
  StepUnderflow,     // adaptive: the step needed for the tolerance fell below the minimum step
  MaxStepsExceeded,  // adaptive: more trial steps than AdaptiveOptions::max_steps
};
const char* to_string(IntegratorStatus status);

struct IntegrationResult {
  IntegratorStatus status = IntegratorStatus::Ok;
  double t = 0.0;        // time reached; x holds the state there
  long steps = 0;        // accepted steps
  long rejected = 0;     // rejected trial steps (adaptive only)
  long evaluations = 0;  // calls of f
  double h_last = 0.0;   // last accepted step
  bool ok() const { return status == IntegratorStatus::Ok; }
};

// The default projection: none.
struct NoProjection {
  void operator()(double /*t*/, StateVector& /*x*/) const noexcept {}
};

// ---- Butcher tableaux -------------------------------------------------------------------------
// Each tableau gives the nodes c, the strictly lower-triangular matrix a and the weights b of
// the propagated solution (kStages stages, order kOrder).

// Bogacki-Shampine 3(2): P. Bogacki, L. F. Shampine, "A 3(2) pair of Runge-Kutta formulas",
// Appl. Math. Lett. 2(4):321-325, 1989. The propagated 3rd-order solution uses three stages;
// the fourth (FSAL) stage only serves the embedded 2nd-order error estimate
// b* = [7/24, 1/4, 1/3, 1/8], which a fixed-step solver does not need (Simulink's fixed-step
// ode3 likewise takes three derivative evaluations per step).
struct BogackiShampine3Tableau {
  static constexpr const char* kName = "Bogacki-Shampine 3";
  static constexpr int kStages = 3;
  static constexpr int kOrder = 3;
  static constexpr double c[kStages] = {0.0, 1.0 / 2.0, 3.0 / 4.0};
  static constexpr double a[kStages][kStages] = {
      {0.0, 0.0, 0.0},
      {1.0 / 2.0, 0.0, 0.0},
      {0.0, 3.0 / 4.0, 0.0},
  };
  static constexpr double b[kStages] = {2.0 / 9.0, 1.0 / 3.0, 4.0 / 9.0};
};

// Classic Runge-Kutta 4 (W. Kutta 1901); E. Hairer, S. P. Norsett, G. Wanner, "Solving Ordinary
// Differential Equations I", 2nd ed., Springer 1993, Table II.1.2 (left).
struct ClassicRk4Tableau {
  static constexpr const char* kName = "classic RK4";
  static constexpr int kStages = 4;
  static constexpr int kOrder = 4;
  static constexpr double c[kStages] = {0.0, 1.0 / 2.0, 1.0 / 2.0, 1.0};
  static constexpr double a[kStages][kStages] = {
      {0.0, 0.0, 0.0, 0.0},
      {1.0 / 2.0, 0.0, 0.0, 0.0},
      {0.0, 1.0 / 2.0, 0.0, 0.0},
      {0.0, 0.0, 1.0, 0.0},
  };
  static constexpr double b[kStages] = {1.0 / 6.0, 1.0 / 3.0, 1.0 / 3.0, 1.0 / 6.0};
};

// Dormand-Prince 5(4): J. R. Dormand, P. J. Prince, "A family of embedded Runge-Kutta
// formulae", J. Comput. Appl. Math. 6(1):19-26, 1980; coefficients as in Hairer, Norsett,
// Wanner I, Table II.5.2 (and their code DOPRI5). Seven stages with FSAL: the 7th stage is
// evaluated at the new 5th-order solution (its row of a equals b), so an accepted step costs six
// new evaluations. b is the 5th-order solution (local extrapolation), b_hat the embedded 4th
// order one; e = b - b_hat gives the error estimate. As a fixed-step method only the first six
// stages are needed (b[6] = 0): kStages = 6, kStagesFsal = 7.
struct DormandPrince54Tableau {
  static constexpr const char* kName = "Dormand-Prince 5(4)";
  static constexpr int kStages = 6;
  static constexpr int kStagesFsal = 7;
  static constexpr int kOrder = 5;
  static constexpr int kOrderEmbedded = 4;
  static constexpr double c[kStagesFsal] = {0.0, 1.0 / 5.0, 3.0 / 10.0, 4.0 / 5.0, 8.0 / 9.0,
                                            1.0, 1.0};
  static constexpr double a[kStagesFsal][kStagesFsal] = {
      {0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0},
      {1.0 / 5.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0},
      {3.0 / 40.0, 9.0 / 40.0, 0.0, 0.0, 0.0, 0.0, 0.0},
      {44.0 / 45.0, -56.0 / 15.0, 32.0 / 9.0, 0.0, 0.0, 0.0, 0.0},
      {19372.0 / 6561.0, -25360.0 / 2187.0, 64448.0 / 6561.0, -212.0 / 729.0, 0.0, 0.0, 0.0},
      {9017.0 / 3168.0, -355.0 / 33.0, 46732.0 / 5247.0, 49.0 / 176.0, -5103.0 / 18656.0, 0.0,
       0.0},
      {35.0 / 384.0, 0.0, 500.0 / 1113.0, 125.0 / 192.0, -2187.0 / 6784.0, 11.0 / 84.0, 0.0},
  };
  static constexpr double b[kStagesFsal] = {35.0 / 384.0,     0.0,         500.0 / 1113.0,
                                            125.0 / 192.0,    -2187.0 / 6784.0,
                                            11.0 / 84.0,      0.0};
  static constexpr double b_hat[kStagesFsal] = {5179.0 / 57600.0,    0.0,
                                                7571.0 / 16695.0,    393.0 / 640.0,
                                                -92097.0 / 339200.0, 187.0 / 2100.0,
                                                1.0 / 40.0};
  // e = b - b_hat (Hairer's E1..E7, written out to avoid cancellation).
  static constexpr double e[kStagesFsal] = {71.0 / 57600.0,     0.0,          -71.0 / 16695.0,
                                            71.0 / 1920.0,      -17253.0 / 339200.0,
                                            22.0 / 525.0,       -1.0 / 40.0};
};

// ---- Fixed-step explicit Runge-Kutta -------------------------------------------------------------
template <class Tableau>
class ExplicitRungeKutta {
 public:
  using tableau = Tableau;
  static constexpr int kStages = Tableau::kStages;
  static constexpr int kOrder = Tableau::kOrder;

  ExplicitRungeKutta() = default;
  explicit ExplicitRungeKutta(int state_size) { resize(state_size); }

  // Sizes the stages (inline storage: no allocation). Done automatically on a size change.
  void resize(int state_size) {
    for (auto& k : k_) k.setZero(state_size);
    stage_.setZero(state_size);
    x_new_.setZero(state_size);
  }

  // One step x(t) -> x(t + h) in place (no projection: apply it yourself). If the new state (or
  // a derivative) is not finite, x is left unchanged and NonFinite returned.
  template <class F>
  IntegratorStatus step(F&& f, double t, StateVector& x, double h) {
    if (x.size() == 0 || !std::isfinite(h) || !std::isfinite(t)) {
      return IntegratorStatus::InvalidArgument;
    }
    if (k_[0].size() != x.size()) resize(static_cast<int>(x.size()));
    for (int s = 0; s < kStages; ++s) {
      if (s == 0) {
        f(t, std::as_const(x), k_[0]);
      } else {
        stage_ = x;
        for (int j = 0; j < s; ++j) {
          if (Tableau::a[s][j] != 0.0) stage_.noalias() += (h * Tableau::a[s][j]) * k_[j];
        }
        f(t + Tableau::c[s] * h, std::as_const(stage_), k_[s]);
      }
      ++evaluations_;
    }
    x_new_ = x;
    for (int s = 0; s < kStages; ++s) {
      if (Tableau::b[s] != 0.0) x_new_.noalias() += (h * Tableau::b[s]) * k_[s];
    }
    if (!x_new_.allFinite()) return IntegratorStatus::NonFinite;
    x = x_new_;
    return IntegratorStatus::Ok;
  }

  // Steps of h from t0 to t1, the last one adjusted to land exactly on t1 (when (t1 - t0) / h
  // is an integer up to rounding, all steps are h), project(t, x) after each. Step i starts at
  // t0 + i h (no accumulated time drift). On failure x is the state at result.t.
  template <class F, class P = NoProjection>
  IntegrationResult integrate(F&& f, double t0, double t1, StateVector& x, double h,
                              P&& project = P{}) {
    IntegrationResult r;
    r.t = t0;
    if (!(h > 0.0) || !std::isfinite(h) || !std::isfinite(t0) || !std::isfinite(t1) ||
        t1 < t0 || x.size() == 0) {
      r.status = IntegratorStatus::InvalidArgument;
      return r;
    }
    const long evals0 = evaluations_;
    const double ratio = (t1 - t0) / h;
    long n_steps = std::lround(ratio);
    if (std::fabs(ratio - static_cast<double>(n_steps)) > 1e-9 * std::max(1.0, ratio)) {
      n_steps = static_cast<long>(std::ceil(ratio));
    }
    for (long i = 0; i < n_steps; ++i) {
      const double t = t0 + static_cast<double>(i) * h;
      const double t_next = (i + 1 == n_steps) ? t1 : t0 + static_cast<double>(i + 1) * h;
      const IntegratorStatus s = step(f, t, x, t_next - t);
      r.evaluations = evaluations_ - evals0;
      if (s != IntegratorStatus::Ok) {
        r.status = s;
        return r;
      }
      project(t_next, x);
      r.t = t_next;
      r.h_last = t_next - t;
      ++r.steps;
    }
    return r;
  }

  // Total derivative evaluations since construction.
  long evaluations() const { return evaluations_; }

 private:
  std::array<StateVector, kStages> k_;
  StateVector stage_, x_new_;
  long evaluations_ = 0;
};

using BogackiShampine3 = ExplicitRungeKutta<BogackiShampine3Tableau>;  // "ode3"
using ClassicRk4 = ExplicitRungeKutta<ClassicRk4Tableau>;              // "ode4"
using DormandPrince5Fixed = ExplicitRungeKutta<DormandPrince54Tableau>;  // 5th order, fixed h

// Fixed-step method chosen at run time (configuration files, command line).
enum class FixedStepMethod { Bs3, Rk4 };  // "ode3" (the paper's), "ode4"
const char* to_string(FixedStepMethod method);
// Accepts "ode3", "bs3", "bogacki-shampine", "ode4", "rk4" (case-insensitive).
std::optional<FixedStepMethod> parse_fixed_step_method(std::string_view name);

class FixedStepIntegrator {
 public:
  explicit FixedStepIntegrator(FixedStepMethod method = FixedStepMethod::Bs3)
      : method_(method) {}
  FixedStepMethod method() const { return method_; }
  void set_method(FixedStepMethod method) { method_ = method; }
  int order() const { return method_ == FixedStepMethod::Bs3 ? 3 : 4; }

  template <class F>
  IntegratorStatus step(F&& f, double t, StateVector& x, double h) {
    return method_ == FixedStepMethod::Bs3 ? bs3_.step(f, t, x, h)
                                                        : rk4_.step(f, t, x, h);
  }
  template <class F, class P = NoProjection>
  IntegrationResult integrate(F&& f, double t0, double t1, StateVector& x, double h,
                              P&& project = P{}) {
    return method_ == FixedStepMethod::Bs3
               ? bs3_.integrate(f, t0, t1, x, h, project)
               : rk4_.integrate(f, t0, t1, x, h, project);
  }

 private:
  FixedStepMethod method_;
  BogackiShampine3 bs3_;
  ClassicRk4 rk4_;
};

// ---- Adaptive Dormand-Prince 5(4) ------------------------------------------------------------
// Step-size control as in Hairer, Norsett, Wanner I, section II.4 and their DOPRI5 code:
// err = sqrt(mean_i (e_i / (atol + rtol max(|x_i|, |x_new_i|)))^2), a step is accepted when
// err <= 1, and the next step is
//   h_new = h * clamp(safety * err^-(1/5 - 0.75 beta) * err_old^beta, factor_min, factor_max)
// (beta = 0: the elementary controller; beta = 0.04: DOPRI5's PI stabilisation), never larger
// than h after a rejection. A trial step with a NaN/Inf is rejected and retried with
// h * factor_min; if that underflows the result is NonFinite.
struct AdaptiveOptions {
  double rtol = 1e-6;
  double atol = 1e-9;
  double h_initial = 0.0;  // first trial step; <= 0: the integrator's own estimate (HNW II.4)
  double h_min = 0.0;      // a needed step below max(h_min, 16 eps |t|) is an underflow
  double h_max = std::numeric_limits<double>::infinity();
  double safety = 0.9;
  double factor_min = 0.2;   // largest step decrease per trial
  double factor_max = 10.0;  // largest step increase per accepted step
  double beta = 0.04;        // PI controller gain (0: elementary controller)
  long max_steps = 100000;   // trial steps (accepted + rejected) per integrate() call
};

class DormandPrince54 {
 public:
  using tableau = DormandPrince54Tableau;
  static constexpr int kStages = tableau::kStagesFsal;

  explicit DormandPrince54(const AdaptiveOptions& options = AdaptiveOptions{})
      : options_(options) {}

  const AdaptiveOptions& options() const { return options_; }
  void set_options(const AdaptiveOptions& options) { options_ = options; }

  // Step the next integrate() call starts with (the last proposal; 0 before the first call).
  double next_step() const { return h_next_; }
  // Forget it: the next call estimates its first step afresh (e.g. after a discontinuity).
  void reset() { h_next_ = 0.0; err_old_ = 1e-4; }

  // Integrates from t0 to t1 (>= t0), landing exactly on t1. Successive calls continue with the
  // last step-size proposal, so a loop over control periods with inputs held in between costs
  // no restart. With a projection, f is re-evaluated after each projected step (the FSAL
  // derivative would belong to the unprojected state).
  template <class F, class P = NoProjection>
  IntegrationResult integrate(F&& f, double t0, double t1, StateVector& x, P&& project = P{});

  long evaluations() const { return evaluations_; }

 private:
  void ensure_size(int n) {
    if (k_[0].size() == n) return;
    for (auto& k : k_) k.setZero(n);
    stage_.setZero(n);
    x_new_.setZero(n);
  }
  bool options_valid() const {
    const AdaptiveOptions& o = options_;
    return o.rtol >= 0.0 && o.atol >= 0.0 && (o.rtol > 0.0 || o.atol > 0.0) &&
           std::isfinite(o.rtol) && std::isfinite(o.atol) && o.h_min >= 0.0 && o.h_max > 0.0 &&
           o.safety > 0.0 && o.safety <= 1.0 && o.factor_min > 0.0 && o.factor_min <= 1.0 &&
           o.factor_max >= 1.0 && o.beta >= 0.0 && o.beta < 0.2 && o.max_steps > 0 &&
           !std::isnan(o.h_initial);
  }
  // Scaled RMS norm of the error estimate.
  double error_norm(const StateVector& x, const StateVector& x_new, const StateVector& err) const {
    double sum = 0.0;
    const auto n = x.size();
    for (Eigen::Index i = 0; i < n; ++i) {
      const double sk =
          options_.atol + options_.rtol * std::max(std::fabs(x[i]), std::fabs(x_new[i]));
      const double q = err[i] / sk;
      sum += q * q;
    }
    return std::sqrt(sum / static_cast<double>(n));
  }
  // Starting step (Hairer, Norsett, Wanner I, II.4; DOPRI5's HINIT). k_[0] holds f(t, x).
  template <class F>
  double initial_step(F& f, double t, const StateVector& x, double h_cap);

  AdaptiveOptions options_;
  std::array<StateVector, kStages> k_;
  StateVector stage_, x_new_;
  double h_next_ = 0.0;
  double err_old_ = 1e-4;
  long evaluations_ = 0;
};

template <class F>
double DormandPrince54::initial_step(F& f, double t, const StateVector& x, double h_cap) {
  const auto n = x.size();
  double dnf = 0.0, dny = 0.0;
  for (Eigen::Index i = 0; i < n; ++i) {
    const double sk = options_.atol + options_.rtol * std::fabs(x[i]);
    dnf += (k_[0][i] / sk) * (k_[0][i] / sk);
    dny += (x[i] / sk) * (x[i] / sk);
  }
  double h = (dnf <= 1e-10 || dny <= 1e-10) ? 1e-6 : 0.01 * std::sqrt(dny / dnf);
  h = std::min(h, h_cap);
  // One explicit Euler step to estimate the second derivative.
  stage_ = x;
  stage_.noalias() += h * k_[0];
  f(t + h, std::as_const(stage_), k_[1]);
  ++evaluations_;
  double der2 = 0.0;
  for (Eigen::Index i = 0; i < n; ++i) {
    const double sk = options_.atol + options_.rtol * std::fabs(x[i]);
    const double q = (k_[1][i] - k_[0][i]) / sk;
    der2 += q * q;
  }
  der2 = std::sqrt(der2) / h;
  const double der12 = std::max(std::fabs(der2), std::sqrt(dnf));
  double h1;
  if (!std::isfinite(der12)) {
    h1 = h * 1e-3;  // the Euler probe blew up: start small, the controller will recover
  } else if (der12 <= 1e-15) {
    h1 = std::max(1e-6, h * 1e-3);
  } else {
    h1 = std::pow(0.01 / der12, 1.0 / (tableau::kOrderEmbedded + 1));
  }
  return std::min({100.0 * h, h1, h_cap});
}

template <class F, class P>
IntegrationResult DormandPrince54::integrate(F&& f, double t0, double t1, StateVector& x,
                                             P&& project) {
  using T = tableau;
  constexpr bool kHasProjection = !std::is_same_v<std::decay_t<P>, NoProjection>;
  IntegrationResult r;
  r.t = t0;
  if (!options_valid() || !std::isfinite(t0) || !std::isfinite(t1) || t1 < t0 ||
      x.size() == 0) {
    r.status = IntegratorStatus::InvalidArgument;
    return r;
  }
  if (t1 == t0) return r;
  const int n = static_cast<int>(x.size());
  ensure_size(n);
  const long evals0 = evaluations_;
  const auto finish = [&](IntegratorStatus s) {
    r.status = s;
    r.evaluations = evaluations_ - evals0;
    return r;
  };

  f(t0, std::as_const(x), k_[0]);
  ++evaluations_;
  if (!k_[0].allFinite()) return finish(IntegratorStatus::NonFinite);

  const double span = t1 - t0;
  const double h_cap = std::min(options_.h_max, span);
  double h = h_next_;
  if (!(h > 0.0)) h = options_.h_initial > 0.0 ? options_.h_initial : initial_step(f, t0, x, h_cap);
  h = std::min(h, options_.h_max);

  const double alpha = 1.0 / (T::kOrderEmbedded + 1) - 0.75 * options_.beta;
  double t = t0;
  bool rejected_last = false;
  bool nonfinite_last = false;
  long trials = 0;
  constexpr double kEps = std::numeric_limits<double>::epsilon();

  while (t < t1) {
    if (trials >= options_.max_steps) return finish(IntegratorStatus::MaxStepsExceeded);
    const double h_floor = std::max(options_.h_min, 16.0 * kEps * std::max(1.0, std::fabs(t)));
    // Land on t1; stretch a step by up to 1 % rather than leave a sliver (as DOPRI5 does).
    bool last = false;
    double h_step = h;
    if (t + 1.01 * h >= t1) {
      h_step = t1 - t;
      last = true;
    }
    if (h_step < h_floor && !last) {
      return finish(nonfinite_last ? IntegratorStatus::NonFinite
                                   : IntegratorStatus::StepUnderflow);
    }
    if (!(h_step > 0.0)) {  // t1 - t below resolution: we are there
      t = t1;
      break;
    }
    ++trials;

    // Stages 2..7; stage 7 is evaluated at the 5th-order solution x_new (FSAL).
    for (int s = 1; s < kStages; ++s) {
      StateVector& y = (s == kStages - 1) ? x_new_ : stage_;
      y = x;
      for (int j = 0; j < s; ++j) {
        if (T::a[s][j] != 0.0) y.noalias() += (h_step * T::a[s][j]) * k_[j];
      }
      f(t + T::c[s] * h_step, std::as_const(y), k_[s]);
      ++evaluations_;
    }
    // Error estimate h * sum e_i k_i, into stage_.
    stage_.setZero();
    for (int s = 0; s < kStages; ++s) {
      if (T::e[s] != 0.0) stage_.noalias() += (h_step * T::e[s]) * k_[s];
    }
    const double err = error_norm(x, x_new_, stage_);

    if (!std::isfinite(err) || !x_new_.allFinite()) {
      // Reject and shrink hard; a genuinely non-finite derivative ends as NonFinite.
      nonfinite_last = true;
      rejected_last = true;
      ++r.rejected;
      if (h_step * options_.factor_min < h_floor) {
        return finish(IntegratorStatus::NonFinite);
      }
      h = h_step * options_.factor_min;
      continue;
    }
    nonfinite_last = false;

    if (err <= 1.0) {
      // Accept.
      const double err_c = std::max(err, 1e-4);
      double fac = std::pow(err_c, alpha) / std::pow(err_old_, options_.beta) / options_.safety;
      fac = std::clamp(fac, 1.0 / options_.factor_max, 1.0 / options_.factor_min);
      double h_new = h_step / fac;
      if (rejected_last) h_new = std::min(h_new, h_step);
      h_new = std::min(h_new, options_.h_max);
      err_old_ = err_c;

      x = x_new_;
      t = last ? t1 : t + h_step;
      ++r.steps;
      r.h_last = h_step;
      r.t = t;
      if constexpr (kHasProjection) {
        project(t, x);
        if (t < t1) {
          f(t, std::as_const(x), k_[0]);
          ++evaluations_;
          if (!k_[0].allFinite()) return finish(IntegratorStatus::NonFinite);
        }
      } else {
        k_[0] = k_[kStages - 1];
      }
      // A step shortened to land on t1 says little about the next one: keep the proposal.
      h_next_ = (last && h_step < h) ? h : h_new;
      h = h_new;
      rejected_last = false;
    } else {
      // Reject: shrink (never by more than factor_min).
      const double fac = std::min(1.0 / options_.factor_min, std::pow(err, alpha) / options_.safety);
      h = h_step / fac;
      rejected_last = true;
      ++r.rejected;
    }
  }
  r.t = t1;
  return finish(IntegratorStatus::Ok);
}

}  // namespace spacehil
