#include "spacehil/identification/excitation.hpp"

#include <Eigen/Eigenvalues>
#include <cmath>
#include <random>

#include "spacehil/dynamics/rigid_body_dynamics.hpp"
#include "spacehil/kinematics/kinematics.hpp"

namespace spacehil::identification {

void FourierTrajectory::evaluate(double t, VectorJ& q, VectorJ& dq, VectorJ& ddq) const {
  const int nj = n(), L = harmonics();
  const double wf = 2.0 * M_PI / period;
  q.resize(nj);
  dq.resize(nj);
  ddq.resize(nj);
  for (int j = 0; j < nj; ++j) {
    double x = q0[j], v = 0.0, acc = 0.0;
    for (int l = 1; l <= L; ++l) {
      const double w = wf * l, s = std::sin(w * t), c = std::cos(w * t);
      const double al = a(j, l - 1), bl = b(j, l - 1);
      x += al / w * s - bl / w * c;
      v += al * c + bl * s;
      acc += w * (-al * s + bl * c);
    }
    q[j] = x;
    dq[j] = v;
    ddq[j] = acc;
  }
}

void FourierTrajectory::make_rest() {
  const int L = harmonics();
  for (int j = 0; j < n(); ++j) {
    double sa = 0.0, sb = 0.0;
    for (int l = 2; l <= L; ++l) {
      sa += a(j, l - 1);
      sb += l * b(j, l - 1);
    }
    a(j, 0) = -sa;
    b(j, 0) = -sb;
  }
}

ExcitationLimits limits_from_model(const Arm& arm, double margin_deg, double velocity_scale,
                                   double acceleration_max, double torque_scale) {
  const int n = arm.n;
  ExcitationLimits lim;
  lim.q_min.resize(n);
  lim.q_max.resize(n);
  lim.dq_max.resize(n);
  lim.ddq_max.resize(n);
  lim.tau_max.resize(n);
  const double margin = margin_deg * M_PI / 180.0;
  for (int j = 0; j < n; ++j) {
    const JointLimits& l = arm.links[j].limits;
    lim.q_min[j] = (std::isfinite(l.position_min) ? l.position_min : -M_PI) + margin;
    lim.q_max[j] = (std::isfinite(l.position_max) ? l.position_max : M_PI) - margin;
    lim.dq_max[j] = velocity_scale * (std::isfinite(l.velocity_max) ? l.velocity_max : 2.0);
    lim.ddq_max[j] = acceleration_max;
    lim.tau_max[j] = torque_scale * (std::isfinite(l.torque_max) ? l.torque_max : 1e3);
  }
  return lim;
}

ExcitationCheck check_excitation(const FixedBaseModel& prior, const BaseParameters& base,
                                 const RegressorOptions& regressor, const FourierTrajectory& tr,
                                 const ExcitationLimits& lim, int samples) {
  const int n = prior.arm.n, nb = base.rank;
  ExcitationCheck c;
  c.peak_q_min = VectorJ::Constant(n, INFINITY);
  c.peak_q_max = VectorJ::Constant(n, -INFINITY);
  c.peak_dq = VectorJ::Zero(n);
  c.peak_ddq = VectorJ::Zero(n);
  c.peak_tau = VectorJ::Zero(n);
  Data d(prior);
  Eigen::MatrixXd Y(n, base.columns), Yb(n, nb), A = Eigen::MatrixXd::Zero(nb, nb);
  VectorJ q, dq, ddq;
  double worst = 0.0;
  const auto excess = [&](double value, double limit, const std::string& what) {
    const double e = value / limit - 1.0;
    if (e > 0.0) {
      c.violation += e;
      if (e > worst) worst = e, c.worst = what;
    }
  };
  // Base frame: the arm base origin of the FK is r_base_ine with axes R_ine_base.
  for (int k = 0; k < samples; ++k) {
    const double t = tr.period * k / samples;
    tr.evaluate(t, q, dq, ddq);
    joint_torque_regressor(prior, d, q, dq, ddq, Y, regressor);
    base.reduce(Y, Yb);
    A.selfadjointView<Eigen::Lower>().rankUpdate(Yb.transpose());
    rnea(prior, d, q, dq, ddq);
    for (int j = 0; j < n; ++j) {
      c.peak_q_min[j] = std::min(c.peak_q_min[j], q[j]);
      c.peak_q_max[j] = std::max(c.peak_q_max[j], q[j]);
      c.peak_dq[j] = std::max(c.peak_dq[j], std::abs(dq[j]));
      c.peak_ddq[j] = std::max(c.peak_ddq[j], std::abs(ddq[j]));
      c.peak_tau[j] = std::max(c.peak_tau[j], std::abs(d.tau[j]));
    }
    // Floor and self collision (rnea ran forward_kinematics at this q).
    const Matrix3d R = d.R_ine_base.transpose();
    std::array<Vector3d, kMaxJoints + 1> r{};
    for (int i = 0; i < n; ++i) r[i] = R * (d.r_link_ine[i] - d.r_base_ine);
    r[n] = R * (d.ee[0].r_ee_ine - d.r_base_ine);
    for (int i = 1; i <= n; ++i) excess(lim.floor_z + 0.5, r[i].z() + 0.5, "floor");
    for (int i = 0; i <= n; ++i)
      for (int k2 = i + 3; k2 <= n; ++k2) {
        const double dist = (r[i] - r[k2]).norm();
        excess(lim.min_clearance, std::max(dist, 1e-9), "self clearance");
      }
  }
  for (int j = 0; j < n; ++j) {
    const std::string J = " of joint " + std::to_string(j + 1);
    const double span = lim.q_max[j] - lim.q_min[j];
    if (c.peak_q_max[j] > lim.q_max[j]) excess(span + c.peak_q_max[j] - lim.q_max[j], span, "position" + J);
    if (c.peak_q_min[j] < lim.q_min[j]) excess(span + lim.q_min[j] - c.peak_q_min[j], span, "position" + J);
    excess(c.peak_dq[j], lim.dq_max[j], "velocity" + J);
    excess(c.peak_ddq[j], lim.ddq_max[j], "acceleration" + J);
    excess(c.peak_tau[j], lim.tau_max[j], "torque" + J);
  }
  A = A.selfadjointView<Eigen::Lower>();
  const Eigen::VectorXd s = A.diagonal().cwiseMax(1e-300).cwiseSqrt().cwiseInverse();
  const Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> es(s.asDiagonal() * A * s.asDiagonal(), Eigen::EigenvaluesOnly);
  const double lo = es.eigenvalues().minCoeff(), hi = es.eigenvalues().maxCoeff();
  c.condition_number = lo > 0.0 ? std::sqrt(hi / lo) : INFINITY;
  return c;
}

namespace {

// Offsets in the middle of the range; coefficients in +-1; the whole trajectory scaled
// (amplitudes about q0) until every limit holds.
FourierTrajectory scaled_into_limits(FourierTrajectory tr, const FixedBaseModel& prior, const BaseParameters& base,
                                     const RegressorOptions& regressor, const ExcitationLimits& lim) {
  for (int k = 0; k < 40; ++k) {
    const ExcitationCheck c = check_excitation(prior, base, regressor, tr, lim, 200);
    if (c.violation == 0.0) return tr;
    tr.a *= 0.8;
    tr.b *= 0.8;
  }
  return tr;
}

double objective(const FixedBaseModel& prior, const BaseParameters& base, const RegressorOptions& regressor,
                 const FourierTrajectory& tr, const ExcitationLimits& lim, int samples) {
  const ExcitationCheck c = check_excitation(prior, base, regressor, tr, lim, samples);
  const double cond = std::isfinite(c.condition_number) ? c.condition_number : 1e12;
  return std::log(cond) + 50.0 * c.violation;
}

}  // namespace

FourierTrajectory random_fourier(const FixedBaseModel& prior, const ExcitationLimits& lim, double period,
                                 int harmonics, std::uint64_t seed, const BaseParameters& base,
                                 const RegressorOptions& regressor) {
  const int n = prior.arm.n;
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  FourierTrajectory tr;
  tr.period = period;
  tr.q0.resize(n);
  tr.a.resize(n, harmonics);
  tr.b.resize(n, harmonics);
  for (int j = 0; j < n; ++j) {
    tr.q0[j] = 0.5 * (lim.q_min[j] + lim.q_max[j]);
    for (int l = 0; l < harmonics; ++l) {
      tr.a(j, l) = 0.5 * lim.dq_max[j] * u(rng);
      tr.b(j, l) = 0.5 * lim.dq_max[j] * u(rng);
    }
  }
  tr.make_rest();
  return scaled_into_limits(tr, prior, base, regressor, lim);
}

ExcitationDesign design_excitation(const FixedBaseModel& prior, const ExcitationLimits& lim,
                                   const ExcitationOptions& o) {
  const BaseParameters base = base_parameters(prior, o.regressor);
  ExcitationDesign best;
  double best_f = INFINITY;
  const int n = prior.arm.n, L = o.harmonics;
  for (int r = 0; r < o.restarts; ++r) {
    FourierTrajectory tr = random_fourier(prior, lim, o.period, L, o.seed + static_cast<std::uint64_t>(r), base, o.regressor);
    if (r == 0)
      best.random_condition_number = check_excitation(prior, base, o.regressor, tr, lim, 400).condition_number;
    double f = objective(prior, base, o.regressor, tr, lim, o.samples);
    // Pattern search over the free coefficients (harmonics 2..L of a and b, and q0); the first
    // harmonic follows from the rest conditions.
    double step = 0.3;
    for (int it = 0; it < o.iterations && step > 1e-3; ++it) {
      bool improved = false;
      for (int j = 0; j < n; ++j) {
        for (int which = 0; which < 3; ++which) {
          for (int l = (which == 2 ? 0 : 1); l < (which == 2 ? 1 : L); ++l) {
            double& x = which == 0 ? tr.a(j, l) : which == 1 ? tr.b(j, l) : tr.q0[j];
            const double scale = which == 2 ? 0.2 * (lim.q_max[j] - lim.q_min[j]) : lim.dq_max[j];
            for (double sgn : {1.0, -1.0}) {
              const double old = x;
              x = old + sgn * step * scale;
              tr.make_rest();
              const double fn = objective(prior, base, o.regressor, tr, lim, o.samples);
              if (fn < f) {
                f = fn;
                improved = true;
                break;
              }
              x = old;
              tr.make_rest();
            }
          }
        }
      }
      if (!improved) step *= 0.5;
    }
    if (f < best_f) {
      best_f = f;
      best.trajectory = tr;
    }
  }
  // The search saw `samples` instants per period; a peak between them may pass a limit a
  // little: shrink the amplitudes (which keeps the rest conditions) until the fine check holds.
  best.check = check_excitation(prior, base, o.regressor, best.trajectory, lim, 400);
  for (int k = 0; k < 60 && best.check.violation > 0.0; ++k) {
    best.trajectory.a *= 0.98;
    best.trajectory.b *= 0.98;
    best.check = check_excitation(prior, base, o.regressor, best.trajectory, lim, 400);
  }
  return best;
}

}  // namespace spacehil::identification
