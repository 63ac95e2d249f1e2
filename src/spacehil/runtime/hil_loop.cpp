#include "spacehil/runtime/hil_loop.hpp"

#include <sched.h>
#include <sys/mman.h>

#include <cerrno>
#include <cmath>
#include <cstring>
#include <ctime>

#include "spacehil/model/rotations.hpp"

namespace spacehil {
namespace {

// The paper's loop (section 3.2, figure 14): ~40 Hz with occasional much longer iterations.
constexpr double kPaperPeriod = 0.025;
constexpr double kPaperLongProbability = 0.015;
constexpr double kPaperLongMin = 0.05;
constexpr double kPaperLongMax = 0.25;

void copy3(Vec3Array& dst, const Vector3d& v) { dst = {v.x(), v.y(), v.z()}; }
void copyj(JointArray& dst, const VectorJ& v) {
  for (int i = 0; i < v.size(); ++i) dst[i] = v[i];
}

double rotation_angle(const Matrix3d& R) {
  return std::acos(std::fmax(-1.0, std::fmin(1.0, 0.5 * (R.trace() - 1.0))));
}

timespec add_seconds(timespec t, double s) {
  const auto ns = static_cast<long long>(std::llround(s * 1e9));
  t.tv_sec += static_cast<time_t>(ns / 1000000000LL);
  t.tv_nsec += static_cast<long>(ns % 1000000000LL);
  if (t.tv_nsec >= 1000000000L) {
    t.tv_nsec -= 1000000000L;
    ++t.tv_sec;
  }
  return t;
}

double seconds_between(const timespec& a, const timespec& b) {
  return static_cast<double>(b.tv_sec - a.tv_sec) + 1e-9 * static_cast<double>(b.tv_nsec - a.tv_nsec);
}

}  // namespace

const char* to_string(RunStatus status) {
  switch (status) {
    case RunStatus::Completed: return "completed";
    case RunStatus::RobotLost: return "robot connection lost";
    case RunStatus::RobotFault: return "robot fault";
    case RunStatus::ControllerFault: return "controller fault";
    case RunStatus::Interrupted: return "interrupted";
  }
  return "unknown";
}

HilLoop::HilLoop(const Scenario& scenario, RobotInterface& robot, LoopOptions options)
    : sc_(scenario), robot_(robot), sim_(dynamic_cast<SimulatedRobot*>(&robot)),
      opt_(std::move(options)), plant_(scenario.system, scenario.plant),
      controller_(scenario.system.arm, scenario.controller), rng_(scenario.seed),
      compute_(static_cast<std::size_t>(scenario.duration / scenario.control_period) + 2),
      lateness_(static_cast<std::size_t>(scenario.duration / scenario.control_period) + 2) {
  const int n = scenario.system.arm.n;
  const int slots = scenario.faults.command_delay_cycles + scenario.faults.command_delay_jitter_cycles + 1;
  delay_ring_.assign(static_cast<std::size_t>(slots), VectorJ::Zero(n));
  delay_due_.assign(static_cast<std::size_t>(slots), -1);
  command_.dtheta_desired.setZero(n);
  ctrl_.dtheta_desired.setZero(n);
}

void HilLoop::apply_command(const VectorJ& dtheta, std::uint32_t& faults) {
  const FaultOptions& f = sc_.faults;
  std::uniform_real_distribution<double> u(0.0, 1.0);
  const auto k = static_cast<std::int64_t>(cycle_);
  // Delay: the command becomes due some cycles later; the newest due command is sent.
  int delay = f.command_delay_cycles;
  if (f.command_delay_jitter_cycles > 0)
    delay += std::uniform_int_distribution<int>(0, f.command_delay_jitter_cycles)(rng_);
  const std::size_t slots = delay_ring_.size();
  const std::size_t slot_in = static_cast<std::size_t>(k + delay) % slots;
  delay_ring_[slot_in] = dtheta;
  delay_due_[slot_in] = k + delay;
  if (delay > 0) faults |= kFaultCommandDelayed;
  const std::size_t slot_out = static_cast<std::size_t>(k) % slots;
  if (delay_due_[slot_out] != k) return;  // nothing due this cycle: the robot keeps the last
  if (f.drop_probability > 0.0 && u(rng_) < f.drop_probability) {
    faults |= kFaultCommandDropped;
    ++summary_.dropped_commands;
    return;
  }
  if (delay > 0) ++summary_.delayed_commands;
  command_.dtheta_desired = delay_ring_[slot_out];
  robot_.write(command_);
}

RunSummary HilLoop::run() {
  summary_ = RunSummary{};
  const bool paper = sc_.faults.profile == FaultProfile::Paper;
  const double period = paper ? kPaperPeriod : sc_.control_period;
  const double p_long = paper && sc_.faults.long_iteration_probability == 0.0
                            ? kPaperLongProbability
                            : sc_.faults.long_iteration_probability;
  const double long_min = paper ? kPaperLongMin : sc_.faults.long_iteration_min;
  const double long_max = paper ? kPaperLongMax : sc_.faults.long_iteration_max;
  const auto cycles = static_cast<std::uint64_t>(std::llround(sc_.duration / period));
  std::uniform_real_distribution<double> u(0.0, 1.0);

  if (opt_.realtime) {
    sched_param sp{};
    sp.sched_priority = 80;
    const bool fifo = sched_setscheduler(0, SCHED_FIFO, &sp) == 0;
    const bool locked = mlockall(MCL_CURRENT | MCL_FUTURE) == 0;
    summary_.realtime_scheduling = fifo && locked;
    if (!summary_.realtime_scheduling)
      summary_.message = std::string("warning: real-time scheduling not available (") +
                         (fifo ? "" : "SCHED_FIFO refused; ") + (locked ? "" : "mlockall refused; ") +
                         std::strerror(errno) + "); running with normal priority";
  }

  // A robot that is not simulated paces the loop itself (read() blocks until its next
  // message, e.g. FRI): no sleeping here, and no bare sleep loop to compare with.
  const bool paced_by_clock = opt_.realtime && sim_ != nullptr;
  if (paced_by_clock && opt_.bare_loop_cycles > 0) {
    // The reference: the same absolute-deadline sleep with no work in between.
    SampleStats bare(static_cast<std::size_t>(opt_.bare_loop_cycles));
    timespec wake{};
    clock_gettime(CLOCK_MONOTONIC, &wake);
    for (int i = 0; i < opt_.bare_loop_cycles; ++i) {
      wake = add_seconds(wake, period);
      while (clock_nanosleep(CLOCK_MONOTONIC, TIMER_ABSTIME, &wake, nullptr) == EINTR) {
      }
      timespec now;
      clock_gettime(CLOCK_MONOTONIC, &now);
      bare.add(seconds_between(wake, now));
    }
    summary_.bare_lateness_p50 = bare.percentile(0.5);
    summary_.bare_lateness_p99 = bare.percentile(0.99);
    summary_.bare_lateness_max = bare.max();
  }
  const double wall_start = monotonic_seconds();
  const auto interrupted = [&] { return opt_.interrupt != nullptr && *opt_.interrupt; };
  RobotStatus rs = robot_.read(state_);
  if (rs != RobotStatus::Ok) {
    summary_.status = interrupted() ? RunStatus::Interrupted
                      : rs == RobotStatus::ConnectionLost ? RunStatus::RobotLost
                                                          : RunStatus::RobotFault;
    summary_.message = interrupted() ? "interrupted by the user" : "robot did not answer the first read: " + robot_.error();
    robot_.stop();
    return summary_;
  }
  plant_.reset(sc_.satellite_initial, state_.theta_measured);
  controller_.reset();
  const SatellitePose sat0 = sc_.satellite_initial;
  double t_prev_robot = state_.t;
  const double t_robot_start = state_.t;
  timespec next_wake{};
  clock_gettime(CLOCK_MONOTONIC, &next_wake);
  LogRecord rec;
  const Vector3d Theta_des = euler_zyx_from_matrix(sc_.R_ine_ee_desired);

  for (cycle_ = 0; cycle_ <= cycles; ++cycle_) {
    if (opt_.interrupt != nullptr && *opt_.interrupt) {
      summary_.status = RunStatus::Interrupted;
      summary_.message = "interrupted by the user";
      break;
    }
    std::uint32_t faults = 0;
    if (cycle_ > 0) {
      rs = robot_.read(state_);  // step 1
      if (rs != RobotStatus::Ok) {
        // A signal ends a blocking read() early (the FRI client polls the same flag).
        if (interrupted()) {
          summary_.status = RunStatus::Interrupted;
          summary_.message = "interrupted by the user";
          break;
        }
        summary_.status = rs == RobotStatus::ConnectionLost ? RunStatus::RobotLost : RunStatus::RobotFault;
        summary_.message = robot_.error();
        break;
      }
    }
    const double dt_meas = state_.t - t_prev_robot;
    t_prev_robot = state_.t;

    // Steps 2-5, timed.
    const double c0 = monotonic_seconds();
    bool ok = true;
    if (cycle_ > 0) ok = plant_.update(state_.theta_measured, dt_meas);
    const ModelPlantOutput& po = plant_.output();
    if (ok)
      controller_.update(po.J_d_ine, po.r_ee_ine, po.R_ine_ee, state_.theta_measured,
                         sc_.r_ee_desired_ine, sc_.R_ine_ee_desired, period, ctrl_);
    const double compute = monotonic_seconds() - c0;
    compute_.add(compute);
    if (!ok || !ctrl_.valid) {
      summary_.status = RunStatus::ControllerFault;
      summary_.message = !ok ? "model plant rejected the measurement (non-finite joints or time step)"
                             : "control law produced non-finite velocities";
      break;
    }
    if (ctrl_.velocity_limited) {
      faults |= kFaultVelocityLimited;
      ++summary_.velocity_limited_cycles;
    }
    if (ctrl_.joint_limit_active) faults |= kFaultJointLimitMargin;

    // An overrunning iteration: the robot keeps executing the previous command meanwhile.
    double iteration = period;
    const bool last = cycle_ == cycles;
    if (!last && p_long > 0.0 && u(rng_) < p_long) {
      const double extra = long_min + (long_max - long_min) * u(rng_);
      faults |= kFaultLongIteration;
      ++summary_.long_iterations;
      if (sim_ != nullptr && !opt_.realtime) sim_->advance(extra);
      iteration = period + extra;
    }
    apply_command(ctrl_.dtheta_desired, faults);  // step 6
    faults |= robot_.flags();

    // Log.
    if (opt_.log && cycle_ % static_cast<std::uint64_t>(std::max(1, sc_.output.log_every)) == 0) {
      rec.cycle = cycle_;
      // The measurement's time on the robot's clock: after an overrunning iteration it is later
      // than cycle x period (the robot kept moving meanwhile).
      rec.t = state_.t - t_robot_start;
      rec.t_robot = state_.t;
      rec.period = dt_meas;
      rec.compute_time = compute;
      rec.faults = faults;
      rec.deadline_misses = static_cast<std::uint32_t>(summary_.deadline_misses);
      copyj(rec.theta_measured, state_.theta_measured);
      copyj(rec.theta_commanded, state_.theta_commanded);
      copyj(rec.dtheta_estimated, po.dtheta_estimated);
      copyj(rec.dtheta_desired, ctrl_.dtheta_desired);
      copyj(rec.tau_measured, state_.tau_measured);
      copy3(rec.r_s_ine, po.satellite.r_s_ine);
      copy3(rec.Theta_s_ine, euler_zyx_from_matrix(po.satellite.R_ine_sat));
      rec.q_ine_sat = {po.q_ine_sat.w(), po.q_ine_sat.x(), po.q_ine_sat.y(), po.q_ine_sat.z()};
      copy3(rec.v_s_ine, po.v_s_ine);
      copy3(rec.omega_s_ine, po.omega_s_ine);
      copy3(rec.r_ee_ine, po.r_ee_ine);
      copy3(rec.Theta_ee_ine, euler_zyx_from_matrix(po.R_ine_ee));
      copy3(rec.r_ee_base, state_.r_flange_base);
      copy3(rec.Theta_ee_base, euler_zyx_from_matrix(state_.R_base_flange));
      copy3(rec.r_ee_desired_ine, sc_.r_ee_desired_ine);
      copy3(rec.Theta_ee_desired_ine, Theta_des);
      for (int i = 0; i < 6; ++i) rec.error[static_cast<std::size_t>(i)] = ctrl_.error[i];
      rec.manipulability = ctrl_.manipulability;
      rec.sigma_min = ctrl_.sigma_min;
      rec.damping = ctrl_.damping;
      rec.velocity_scale = ctrl_.velocity_scale;
      if (!opt_.log(rec)) ++summary_.log_records_rejected;
    }
    if (last) break;

    // Time passes: simulated, or paced by the wall clock.
    if (paced_by_clock) {
      next_wake = add_seconds(next_wake, iteration);
      if (sim_ != nullptr) sim_->advance(iteration);
      while (clock_nanosleep(CLOCK_MONOTONIC, TIMER_ABSTIME, &next_wake, nullptr) == EINTR) {
      }
      timespec now;
      clock_gettime(CLOCK_MONOTONIC, &now);
      const double late = seconds_between(next_wake, now);
      lateness_.add(late);
      rec.wake_lateness = late;
      if (late > period) {
        ++summary_.deadline_misses;
        next_wake = now;  // re-anchor rather than trying to catch up
      }
    } else if (sim_ != nullptr) {
      sim_->advance(period);
    }
    if (opt_.progress != nullptr)
      opt_.progress->store(static_cast<double>(cycle_) / static_cast<double>(cycles),
                           std::memory_order_relaxed);
  }
  robot_.stop();
  if (opt_.progress != nullptr) opt_.progress->store(1.0, std::memory_order_relaxed);

  const ModelPlantOutput& po = plant_.output();
  summary_.cycles = cycle_;
  summary_.simulated_time = static_cast<double>(std::min(cycle_, cycles)) * period;
  summary_.wall_time = monotonic_seconds() - wall_start;
  summary_.final_position_error = (sc_.r_ee_desired_ine - po.r_ee_ine).norm();
  summary_.final_orientation_error = rotation_angle(sc_.R_ine_ee_desired * po.R_ine_ee.transpose());
  summary_.satellite_drift = (po.satellite.r_s_ine - sat0.r_s_ine).norm();
  summary_.satellite_rotation = rotation_angle(po.satellite.R_ine_sat * sat0.R_ine_sat.transpose());
  summary_.compute_p50 = compute_.percentile(0.5);
  summary_.compute_p99 = compute_.percentile(0.99);
  summary_.compute_max = compute_.max();
  summary_.lateness_p50 = lateness_.percentile(0.5);
  summary_.lateness_p99 = lateness_.percentile(0.99);
  summary_.lateness_max = lateness_.max();
  return summary_;
}

}  // namespace spacehil
