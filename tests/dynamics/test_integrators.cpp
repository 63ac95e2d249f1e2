// Integrators: observed convergence orders on problems with closed-form solutions, adaptive
// Dormand-Prince tolerance and step economy, failure statuses, zero heap allocation per step.
#include <gtest/gtest.h>

#include <atomic>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <iomanip>
#include <iostream>
#include <limits>
#include <numbers>
#include <string>
#include <vector>

#include "spacehil/dynamics/floating_state.hpp"
#include "spacehil/dynamics/integrators.hpp"
#include "spacehil/model/builtin.hpp"

#include "support/allocation_counter.hpp"

namespace spacehil {
namespace {

// ---- Problems with closed-form solutions ------------------------------------------------------
struct Problem {
  std::string name;
  double t0, t1;
  StateVector x0;
  // f(t, x, dxdt)
  void (*f)(double, const StateVector&, StateVector&);
  // exact solution
  StateVector (*exact)(double);
  // error measure between a numerical and the exact state
  double (*error)(const StateVector&, const StateVector&);
  bool project_quaternion = false;
};

double max_abs_error(const StateVector& a, const StateVector& b) {
  return (a - b).cwiseAbs().maxCoeff();
}

// Harmonic oscillator x'' = -x, x(0) = 1, x'(0) = 0.5: x = cos t + 0.5 sin t.
void oscillator_f(double, const StateVector& x, StateVector& dx) {
  dx[0] = x[1];
  dx[1] = -x[0];
}
StateVector oscillator_exact(double t) {
  StateVector x(2);
  x << std::cos(t) + 0.5 * std::sin(t), -std::sin(t) + 0.5 * std::cos(t);
  return x;
}

// Forced decay y' = -y + sin t, y(0) = 2: y = (y0 + 1/2) e^-t + (sin t - cos t) / 2.
// Non-autonomous: exercises the nodes c.
void forced_f(double t, const StateVector& x, StateVector& dx) { dx[0] = -x[0] + std::sin(t); }
StateVector forced_exact(double t) {
  StateVector x(1);
  x[0] = 2.5 * std::exp(-t) + 0.5 * (std::sin(t) - std::cos(t));
  return x;
}

// Torque-free axisymmetric rigid body, I = diag(I1, I1, I3). State [q_ine_body (w,x,y,z);
// omega_body]. Closed form: omega_b(t) = Rz(lambda t) omega_b(0), lambda = (I3 - I1) / I1 w3,
// and R(t) = Rot(L_ine / I1 * t) R0 Rz(-lambda t), L_ine = R0 I omega_b(0) (constant).
constexpr double kI1 = 2.0, kI3 = 5.0;
const Vector3d kOmega0(0.7, -0.4, 1.3);
Eigen::Quaterniond rigid_q0() {
  return Eigen::Quaterniond(Eigen::AngleAxisd(0.6, Vector3d(1, 2, 3).normalized()));
}
void rigid_f(double, const StateVector& x, StateVector& dx) {
  const Eigen::Quaterniond q(x[0], x[1], x[2], x[3]);
  const Vector3d w = x.segment<3>(4);
  // dq = 1/2 q (x) [0; omega_body]
  const Vector3d qv(q.x(), q.y(), q.z());
  dx[0] = -0.5 * qv.dot(w);
  dx.segment<3>(1) = 0.5 * (q.w() * w + qv.cross(w));
  const Vector3d I(kI1, kI1, kI3);
  const Vector3d Iw = I.cwiseProduct(w);
  dx.segment<3>(4) = (-w.cross(Iw)).cwiseQuotient(I);
}
Matrix3d rigid_R_exact(double t) {
  const Matrix3d R0 = rigid_q0().toRotationMatrix();
  const Vector3d L_over_I1 = R0 * Vector3d(kI1, kI1, kI3).cwiseProduct(kOmega0) / kI1;
  const double lambda = (kI3 - kI1) / kI1 * kOmega0.z();
  return Eigen::AngleAxisd(L_over_I1.norm() * t, L_over_I1.normalized()).toRotationMatrix() * R0 *
         Eigen::AngleAxisd(-lambda * t, Vector3d::UnitZ()).toRotationMatrix();
}
StateVector rigid_exact(double t) {
  const double lambda = (kI3 - kI1) / kI1 * kOmega0.z();
  Eigen::Quaterniond q(rigid_R_exact(t));
  if (t == 0.0) q = rigid_q0();
  StateVector x(7);
  x << q.w(), q.x(), q.y(), q.z(),
      Eigen::AngleAxisd(lambda * t, Vector3d::UnitZ()).toRotationMatrix() * kOmega0;
  return x;
}
// Attitude error as the largest entry of R - R_exact, plus the body-rate error.
double rigid_error(const StateVector& x, const StateVector& ref) {
  const Matrix3d R = Eigen::Quaterniond(x[0], x[1], x[2], x[3]).normalized().toRotationMatrix();
  const Matrix3d R_ref =
      Eigen::Quaterniond(ref[0], ref[1], ref[2], ref[3]).normalized().toRotationMatrix();
  return std::max((R - R_ref).cwiseAbs().maxCoeff(),
                  (x.segment<3>(4) - ref.segment<3>(4)).cwiseAbs().maxCoeff());
}

std::vector<Problem> problems() {
  return {
      {"harmonic oscillator", 0.0, 10.0, oscillator_exact(0.0), oscillator_f, oscillator_exact,
       max_abs_error},
      {"y' = -y + sin t", 0.0, 5.0, forced_exact(0.0), forced_f, forced_exact, max_abs_error},
      {"axisymmetric rigid body", 0.0, 6.0, rigid_exact(0.0), rigid_f, rigid_exact, rigid_error,
       true},
  };
}

// Least-squares slope of log(err) against log(h).
double fitted_slope(const std::vector<double>& h, const std::vector<double>& err) {
  const double n = static_cast<double>(h.size());
  double sx = 0, sy = 0, sxx = 0, sxy = 0;
  for (size_t i = 0; i < h.size(); ++i) {
    const double lx = std::log(h[i]), ly = std::log(err[i]);
    sx += lx;
    sy += ly;
    sxx += lx * lx;
    sxy += lx * ly;
  }
  return (n * sxy - sx * sy) / (n * sxx - sx * sx);
}

struct QuatProjection {
  void operator()(double, StateVector& x) const { x.head<4>().normalize(); }
};

template <class Integrator>
double observed_order(const char* method, const Problem& p, const std::vector<int>& step_counts) {
  std::vector<double> hs, errs;
  Integrator integ;
  std::cout << "  " << method << " on " << p.name << ":\n";
  for (const int N : step_counts) {
    const double h = (p.t1 - p.t0) / N;
    StateVector x = p.x0;
    const IntegrationResult r =
        p.project_quaternion ? integ.integrate(p.f, p.t0, p.t1, x, h, QuatProjection{})
                             : integ.integrate(p.f, p.t0, p.t1, x, h);
    EXPECT_TRUE(r.ok()) << to_string(r.status);
    EXPECT_EQ(r.steps, N);
    EXPECT_DOUBLE_EQ(r.t, p.t1);
    EXPECT_EQ(r.evaluations, static_cast<long>(N) * Integrator::kStages);
    const double e = p.error(x, p.exact(p.t1));
    std::cout << "    h = " << std::setw(9) << h << "  error = " << std::scientific
              << std::setprecision(3) << e << std::defaultfloat << "\n";
    hs.push_back(h);
    errs.push_back(e);
  }
  const double slope = fitted_slope(hs, errs);
  std::cout << "    observed order " << std::setprecision(4) << slope << std::setprecision(6)
            << "\n";
  return slope;
}

TEST(Integrators, ObservedOrderBogackiShampine3) {
  for (const Problem& p : problems()) {
    const double slope = observed_order<BogackiShampine3>("BS3", p, {100, 200, 400, 800, 1600});
    EXPECT_NEAR(slope, 3.0, 0.15) << p.name;
  }
}

TEST(Integrators, ObservedOrderClassicRk4) {
  for (const Problem& p : problems()) {
    const double slope = observed_order<ClassicRk4>("RK4", p, {50, 100, 200, 400, 800});
    EXPECT_NEAR(slope, 4.0, 0.15) << p.name;
  }
}

TEST(Integrators, ObservedOrderDormandPrinceFixedStep) {
  // Checks the DOPRI5 tableau (a, c and the 5th-order weights) independently of step control.
  for (const Problem& p : problems()) {
    const double slope = observed_order<DormandPrince5Fixed>("DOPRI5 (fixed h)", p,
                                                             {20, 40, 80, 160});
    EXPECT_NEAR(slope, 5.0, 0.25) << p.name;
  }
}

TEST(Integrators, TableauxAreConsistent) {
  // Row sums of a equal c; weights sum to one (order >= 1 conditions), b^T c = 1/2.
  auto check = [](const auto& T, int stages) {
    double sb = 0.0, sbc = 0.0;
    for (int i = 0; i < stages; ++i) {
      double row = 0.0;
      for (int j = 0; j < stages; ++j) row += T.a[i][j];
      EXPECT_NEAR(row, T.c[i], 1e-15) << T.kName << " row " << i;
      sb += T.b[i];
      sbc += T.b[i] * T.c[i];
    }
    EXPECT_NEAR(sb, 1.0, 1e-15) << T.kName;
    EXPECT_NEAR(sbc, 0.5, 1e-15) << T.kName;
  };
  check(BogackiShampine3Tableau{}, 3);
  check(ClassicRk4Tableau{}, 4);
  check(DormandPrince54Tableau{}, 7);
  double sbh = 0.0;
  for (int i = 0; i < 7; ++i) {
    sbh += DormandPrince54Tableau::b_hat[i];
    EXPECT_NEAR(DormandPrince54Tableau::e[i],
                DormandPrince54Tableau::b[i] - DormandPrince54Tableau::b_hat[i], 1e-16);
    EXPECT_DOUBLE_EQ(DormandPrince54Tableau::a[6][i], DormandPrince54Tableau::b[i]);  // FSAL
  }
  EXPECT_NEAR(sbh, 1.0, 1e-15);
}

// ---- Adaptive Dormand-Prince ---------------------------------------------------------------
TEST(Integrators, DormandPrinceMeetsToleranceAndEconomisesSteps) {
  const std::vector<double> tols = {1e-3, 1e-5, 1e-7, 1e-9, 1e-11};
  for (const Problem& p : problems()) {
    std::cout << "  DOPRI5(4) adaptive on " << p.name << " (rtol = atol = tol):\n";
    long prev_steps = std::numeric_limits<long>::max();
    double prev_err = 0.0;
    std::vector<double> errs;
    for (const double tol : tols) {
      AdaptiveOptions o;
      o.rtol = tol;
      o.atol = tol;
      DormandPrince54 integ(o);
      StateVector x = p.x0;
      const IntegrationResult r =
          p.project_quaternion ? integ.integrate(p.f, p.t0, p.t1, x, QuatProjection{})
                               : integ.integrate(p.f, p.t0, p.t1, x);
      ASSERT_TRUE(r.ok()) << to_string(r.status);
      EXPECT_DOUBLE_EQ(r.t, p.t1);
      const double e = p.error(x, p.exact(p.t1));
      std::cout << "    tol = " << std::scientific << std::setprecision(0) << tol
                << "  error = " << std::setprecision(3) << e << std::defaultfloat
                << "  error/tol = " << std::setprecision(3) << e / tol << "  steps = " << r.steps
                << "  rejected = " << r.rejected << "  f evals = " << r.evaluations
                << std::setprecision(6) << "\n";
      // The tolerance controls the local error per step; the global error at the end is a
      // problem-dependent multiple of it (0.1-0.2 for the contractive forced decay, 3-12 for
      // the oscillator and the precessing body after several periods).
      EXPECT_LT(e, 20.0 * tol) << p.name << " tol " << tol;
      errs.push_back(e);
      // Tighter tolerance -> more steps and a smaller error.
      if (tol != tols.front()) {
        EXPECT_GT(r.steps, prev_steps) << p.name << " tol " << tol;
        EXPECT_LT(e, prev_err) << p.name << " tol " << tol;
      }
      prev_steps = r.steps;
      prev_err = e;
      // FSAL: six new evaluations per trial step (+ start and the initial-step probe).
      if (!p.project_quaternion) {
        EXPECT_EQ(r.evaluations, 6 * (r.steps + r.rejected) + 2) << p.name;
      } else {
        EXPECT_EQ(r.evaluations, 6 * (r.steps + r.rejected) + (r.steps - 1) + 2) << p.name;
      }
    }
    // Tolerance proportionality: error ~ tol^1.
    const double slope = fitted_slope(tols, errs);
    std::cout << "    error ~ tol^" << slope << "\n";
    EXPECT_NEAR(slope, 1.0, 0.1) << p.name;
  }
}

TEST(Integrators, DormandPrinceStepsScaleLikeTolToTheMinusOneFifth) {
  // For a 5(4) pair the step count grows like tol^(-1/5): a factor 100 in tol -> 100^0.2 = 2.5.
  const Problem p = problems()[0];
  std::vector<double> tols = {1e-4, 1e-6, 1e-8, 1e-10, 1e-12};
  std::vector<double> steps;
  for (const double tol : tols) {
    AdaptiveOptions o;
    o.rtol = tol;
    o.atol = tol;
    DormandPrince54 integ(o);
    StateVector x = p.x0;
    const IntegrationResult r = integ.integrate(p.f, p.t0, 100.0, x);
    ASSERT_TRUE(r.ok());
    steps.push_back(static_cast<double>(r.steps));
  }
  const double slope = fitted_slope(tols, steps);
  std::cout << "  DOPRI5 steps ~ tol^" << slope << " (expected -0.2)\n";
  EXPECT_NEAR(slope, -0.2, 0.03);
}

TEST(Integrators, DormandPrinceContinuesAcrossCalls) {
  // A loop over control periods (as in the HIL loop) gives the same answer as one call and
  // does not restart the step-size search each period.
  const Problem p = problems()[0];
  AdaptiveOptions o;
  o.rtol = o.atol = 1e-9;
  DormandPrince54 one(o), many(o);
  StateVector x1 = p.x0, x2 = p.x0;
  const IntegrationResult r1 = one.integrate(p.f, 0.0, 10.0, x1);
  ASSERT_TRUE(r1.ok());
  long evals = 0;
  const double period = 0.5;
  for (int k = 0; k < 20; ++k) {
    const IntegrationResult r = many.integrate(p.f, k * period, (k + 1) * period, x2);
    ASSERT_TRUE(r.ok());
    evals += r.evaluations;
    if (k > 0) {
      EXPECT_EQ(r.rejected, 0);
    }
  }
  EXPECT_LT(max_abs_error(x2, oscillator_exact(10.0)), 1e-8);
  EXPECT_LT(max_abs_error(x1, oscillator_exact(10.0)), 1e-8);
  std::cout << "  one call: " << r1.evaluations << " evaluations; 20 periods: " << evals << "\n";
  // Each period costs at least one extra evaluation (f at its start), the lengths are cut to
  // the period boundaries: bounded overhead, no per-period initial-step probing.
  EXPECT_LT(evals, 2 * r1.evaluations + 40);
}

TEST(Integrators, ProjectionRunsAfterEveryAcceptedStep) {
  const Problem p = problems()[2];
  long calls = 0;
  double last_t = -1.0;
  auto project = [&](double t, StateVector& x) {
    ++calls;
    EXPECT_GT(t, last_t);
    last_t = t;
    x.head<4>().normalize();
  };
  BogackiShampine3 bs3;
  StateVector x = p.x0;
  IntegrationResult r = bs3.integrate(p.f, p.t0, p.t1, x, 0.01, project);
  ASSERT_TRUE(r.ok());
  EXPECT_EQ(calls, r.steps);
  EXPECT_DOUBLE_EQ(last_t, p.t1);
  EXPECT_NEAR(x.head<4>().norm(), 1.0, 1e-15);

  calls = 0;
  last_t = -1.0;
  DormandPrince54 dp;
  x = p.x0;
  r = dp.integrate(p.f, p.t0, p.t1, x, project);
  ASSERT_TRUE(r.ok());
  EXPECT_EQ(calls, r.steps);
  EXPECT_DOUBLE_EQ(last_t, p.t1);
}

TEST(Integrators, FixedStepLastStepLandsOnEndTime) {
  // 1 / 0.3 is not an integer: three steps of 0.3 and one of 0.1.
  ClassicRk4 rk4;
  StateVector x(1);
  x[0] = 0.0;
  auto f = [](double t, const StateVector&, StateVector& dx) { dx[0] = 3.0 * t * t; };  // x = t^3
  const IntegrationResult r = rk4.integrate(f, 0.0, 1.0, x, 0.3);
  ASSERT_TRUE(r.ok());
  EXPECT_EQ(r.steps, 4);
  EXPECT_DOUBLE_EQ(r.t, 1.0);
  EXPECT_NEAR(r.h_last, 0.1, 1e-15);
  EXPECT_NEAR(x[0], 1.0, 1e-14);  // RK4 is exact for polynomial quadrature up to degree 3
  // 5 / 0.001 is not exactly 5000 in floating point: still 5000 steps.
  BogackiShampine3 bs3;
  x[0] = 0.0;
  const IntegrationResult r2 = bs3.integrate(f, 0.0, 5.0, x, 0.001);
  EXPECT_EQ(r2.steps, 5000);
  EXPECT_NEAR(x[0], 125.0, 1e-10);
}

// ---- Failure statuses -------------------------------------------------------------------------
TEST(Integrators, NaNInDerivativeGivesErrorStatus) {
  // f turns NaN for t > 0.3025.
  auto f = [](double t, const StateVector& x, StateVector& dx) {
    dx[0] = x[1];
    dx[1] = t > 0.3025 ? std::numeric_limits<double>::quiet_NaN() : -x[0];
  };
  StateVector x0(2);
  x0 << 1.0, 0.0;
  {
    DormandPrince54 dp;
    StateVector x = x0;
    const IntegrationResult r = dp.integrate(f, 0.0, 1.0, x);
    EXPECT_EQ(r.status, IntegratorStatus::NonFinite) << to_string(r.status);
    EXPECT_LE(r.t, 0.3025);
    EXPECT_GT(r.t, 0.3024);  // it shrank the step up to the bad region
    EXPECT_TRUE(x.allFinite());
    EXPECT_NEAR(x[0], std::cos(r.t), 1e-6);  // x is the last accepted state, at r.t
    std::cout << "  DOPRI5 NaN stop at t = " << r.t << " after " << r.steps << " steps, "
              << r.rejected << " rejected\n";
  }
  for (const bool rk4 : {false, true}) {
    FixedStepIntegrator integ(rk4 ? FixedStepMethod::Rk4
                                  : FixedStepMethod::Bs3);
    StateVector x = x0;
    const IntegrationResult r = integ.integrate(f, 0.0, 1.0, x, 0.01);
    EXPECT_EQ(r.status, IntegratorStatus::NonFinite);
    EXPECT_NEAR(r.t, 0.30, 1e-12);  // the step from 0.30 has a stage at 0.305
    EXPECT_TRUE(x.allFinite());
  }
  {
    // NaN at the start.
    auto g = [](double, const StateVector&, StateVector& dx) {
      dx.setConstant(std::numeric_limits<double>::quiet_NaN());
    };
    DormandPrince54 dp;
    StateVector x = x0;
    const IntegrationResult r = dp.integrate(g, 0.0, 1.0, x);
    EXPECT_EQ(r.status, IntegratorStatus::NonFinite);
    EXPECT_EQ(r.t, 0.0);
    EXPECT_EQ(r.steps, 0);
    EXPECT_EQ(x, x0);
  }
}

TEST(Integrators, StepUnderflowAndMaxStepsAreReported) {
  // y' = y^2, y(0) = 1 blows up at t = 1.
  auto f = [](double, const StateVector& x, StateVector& dx) { dx[0] = x[0] * x[0]; };
  StateVector x(1);
  x[0] = 1.0;
  AdaptiveOptions o;
  o.h_min = 1e-10;
  DormandPrince54 dp(o);
  IntegrationResult r = dp.integrate(f, 0.0, 2.0, x);
  EXPECT_EQ(r.status, IntegratorStatus::StepUnderflow) << to_string(r.status);
  // Stops at the numerical pole, which the accumulated error shifts slightly off t = 1.
  EXPECT_NEAR(r.t, 1.0, 1e-5);
  EXPECT_GT(x[0], 1e6);
  EXPECT_TRUE(std::isfinite(x[0]));
  // y = 1 / (1 - t + delta): near the pole only the time shift delta is meaningful.
  EXPECT_NEAR(1.0 - 1.0 / x[0], r.t, 1e-5);
  std::cout << "  y' = y^2: stopped at t = " << std::setprecision(12) << r.t
            << std::setprecision(6) << " (" << to_string(r.status) << "), y = " << x[0] << "\n";

  o.h_min = 0.0;
  o.max_steps = 10;
  dp.set_options(o);
  dp.reset();
  x[0] = 1.0;
  r = dp.integrate(f, 0.0, 2.0, x);
  EXPECT_EQ(r.status, IntegratorStatus::MaxStepsExceeded);
  EXPECT_EQ(r.steps + r.rejected, 10);
}

TEST(Integrators, InvalidArgumentsAreReported) {
  auto f = [](double, const StateVector& x, StateVector& dx) { dx = -x; };
  StateVector x(1);
  x[0] = 1.0;
  ClassicRk4 rk4;
  EXPECT_EQ(rk4.integrate(f, 0.0, 1.0, x, 0.0).status, IntegratorStatus::InvalidArgument);
  EXPECT_EQ(rk4.integrate(f, 0.0, 1.0, x, -0.1).status, IntegratorStatus::InvalidArgument);
  EXPECT_EQ(rk4.integrate(f, 1.0, 0.0, x, 0.1).status, IntegratorStatus::InvalidArgument);
  EXPECT_EQ(rk4.integrate(f, 0.0, std::nan(""), x, 0.1).status,
            IntegratorStatus::InvalidArgument);
  AdaptiveOptions o;
  o.rtol = -1.0;
  DormandPrince54 dp(o);
  EXPECT_EQ(dp.integrate(f, 0.0, 1.0, x).status, IntegratorStatus::InvalidArgument);
  dp.set_options(AdaptiveOptions{});
  EXPECT_EQ(dp.integrate(f, 1.0, 0.0, x).status, IntegratorStatus::InvalidArgument);
  const IntegrationResult r = dp.integrate(f, 1.0, 1.0, x);  // empty interval: nothing to do
  EXPECT_TRUE(r.ok());
  EXPECT_EQ(r.evaluations, 0);
  EXPECT_EQ(x[0], 1.0);
}

TEST(Integrators, MethodNames) {
  EXPECT_EQ(parse_fixed_step_method("ode3"), FixedStepMethod::Bs3);
  EXPECT_EQ(parse_fixed_step_method("BS3"), FixedStepMethod::Bs3);
  EXPECT_EQ(parse_fixed_step_method("RK4"), FixedStepMethod::Rk4);
  EXPECT_EQ(parse_fixed_step_method("ode4"), FixedStepMethod::Rk4);
  EXPECT_FALSE(parse_fixed_step_method("euler").has_value());
  EXPECT_EQ(FixedStepIntegrator(FixedStepMethod::Rk4).order(), 4);
  EXPECT_EQ(FixedStepIntegrator().order(), 3);
}

// ---- No heap allocation ---------------------------------------------------------------------

TEST(Integrators, NoHeapAllocationPerStep) {
  // The counter must see a real allocation (otherwise another definition of malloc won).
  ASSERT_TRUE(test::allocation_counter_works());
  // Eigen's dynamic storage goes through malloc (not operator new): the counter sees it.
  static volatile double sink = 0.0;
  EXPECT_GE(test::heap_allocations_during([] {
              const Eigen::VectorXd v = Eigen::VectorXd::Constant(100, sink + 1.0);
              sink = v.sum();
            }),
            1);

  const SystemModel model = builtin::paper_system();
  const builtin::PaperScenario sc = builtin::paper_scenario();
  FloatingDynamics dyn(model);
  const int n = model.arm.n;
  StateVector x;
  pack_floating_state(SatellitePose{}, sc.theta_initial, VectorV::Zero(6 + n), x);
  dyn.tau_m = VectorJ::Constant(n, 2.0);
  BogackiShampine3 bs3;
  ClassicRk4 rk4;
  FixedStepIntegrator fixed;
  DormandPrince54 dp;
  // Warm up (first-call paths), then count.
  ASSERT_TRUE(bs3.integrate(dyn, 0.0, 0.01, x, 0.005, NormalizeAttitude{}).ok());
  ASSERT_TRUE(dp.integrate(dyn, 0.0, 0.01, x, NormalizeAttitude{}).ok());
  bool all_ok = true;
  const long count = test::heap_allocations_during([&] {
    all_ok &= bs3.integrate(dyn, 0.0, 0.05, x, 0.005, NormalizeAttitude{}).ok();
    all_ok &= rk4.integrate(dyn, 0.0, 0.05, x, 0.005, NormalizeAttitude{}).ok();
    all_ok &= fixed.integrate(dyn, 0.0, 0.05, x, 0.005, NormalizeAttitude{}).ok();
    all_ok &= dp.integrate(dyn, 0.0, 0.05, x, NormalizeAttitude{}).ok();
    all_ok &= bs3.step(dyn, 0.0, x, 0.001) == IntegratorStatus::Ok;
    StateVector paper;
    to_paper_state(x, n, paper);
    all_ok &= paper.allFinite();
  });
  EXPECT_TRUE(all_ok);
  EXPECT_EQ(count, 0) << "heap allocations in the integration loop";

  const FixedBaseModel fb{model.arm};
  FixedBaseDynamics fdyn(fb);
  StateVector y;
  pack_fixed_base_state(sc.theta_initial, VectorJ::Zero(n), y);
  const long count_fixed = test::heap_allocations_during([&] {
    all_ok &= rk4.integrate(fdyn, 0.0, 0.05, y, 0.005).ok();
    all_ok &= dp.integrate(fdyn, 0.0, 0.05, y).ok();
  });
  EXPECT_TRUE(all_ok);
  EXPECT_EQ(count_fixed, 0);
}

}  // namespace
}  // namespace spacehil
