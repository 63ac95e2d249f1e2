#include "spacehil/runtime/hil_loop.hpp"

#include <cmath>
#include <cstdio>
#include <cstring>
#include <numbers>
#include <optional>

#include "spacehil/model/rotations.hpp"
#include "spacehil/runtime/fault_injection.hpp"
#include "spacehil/util/clock.hpp"
#include "spacehil/util/realtime.hpp"

namespace spacehil {
namespace {

double rotation_angle(const Matrix3d& R) {
  return std::acos(std::fmax(-1.0, std::fmin(1.0, 0.5 * (R.trace() - 1.0))));
}

RunStatus status_of(RobotStatus rs) {
  return rs == RobotStatus::ConnectionLost ? RunStatus::RobotLost : RunStatus::RobotFault;
}

}  // namespace

const char* to_string(RunStatus status) {
  switch (status) {
    case RunStatus::Completed: return "completed";
    case RunStatus::RobotLost: return "robot connection lost";
    case RunStatus::RobotFault: return "robot fault";
    case RunStatus::ControllerFault: return "controller fault";
    case RunStatus::Interrupted: return "interrupted";
    case RunStatus::SafetyStop: return "emulation safety stop";
  }
  return "unknown";
}

std::uint64_t loop_cycles(double duration, double period) {
  return static_cast<std::uint64_t>(std::llround(duration / period));
}

HilLoop::HilLoop(const Scenario& scenario, double period, RobotInterface& robot, Pacer& pacer,
                 LoopOptions options)
    : sc_(scenario), period_(period), cycles_(loop_cycles(scenario.duration, period)),
      robot_(robot), pacer_(pacer), opt_(std::move(options)),
      plant_(scenario.system, scenario.plant),
      controller_(scenario.system.arm, scenario.controller),
      capture_(scenario, period, scenario.faults.command_delay_cycles * period),
      emulation_(scenario, period),
      ee_logged_(scenario.controller.task_ee[0]) {
  for (Vector6d& v : twist_ff_) v.setZero();
  for (int k = 0; k < scenario.system.arm.n_ee; ++k)
    targets_[static_cast<std::size_t>(k)] = scenario.target(k);
  store_desired_poses();
  command_.dtheta_desired.setZero(scenario.system.arm.n);
  ctrl_.dtheta_desired.setZero(scenario.system.arm.n);
  pacer_.set_period(period_);
  if (emulation_.enabled() && scenario.fri.command_mode == FriCommandMode::Torque) emulation_torque_.emplace(scenario);
}

RunSummary HilLoop::run() {
  summary_ = RunSummary{};
  pacer_.calibrate();
  const double wall_start = monotonic_seconds();
  if (const RobotStatus rs = robot_.read(state_); rs != RobotStatus::Ok) {
    if (interrupted()) {
      end(RunStatus::Interrupted, "interrupted by the user");
    } else {
      end(status_of(rs), "robot did not answer the first read: " + robot_.error());
    }
    robot_.stop();
    return summary_;
  }
  if (sc_.trajectory.enabled && !trajectory_starts_here()) {
    robot_.stop();
    return summary_;
  }
  plant_.reset(sc_.satellite_initial, state_.theta_measured);
  controller_.reset();
  capture_.reset(sc_.satellite_initial);
  if (emulation_.enabled()) {
    emulation_.reset(sc_.satellite_initial, state_.theta_measured);
    emulation_momentum0_ = emulation_.momentum();
    emulation_observer_min_ = 0.0;
  }
  t_robot_start_ = state_.t;
  double t_prev = state_.t;
  pacer_.start();

  for (cycle_ = 0; cycle_ <= cycles_; ++cycle_) {
    if (interrupted()) {
      end(RunStatus::Interrupted, "interrupted by the user");
      break;
    }
    if (cycle_ > 0 && !read_robot()) break;
    const double dt = state_.t - t_prev;
    t_prev = state_.t;

    const double c0 = monotonic_seconds();
    const bool plant_ok = update_plant(dt);
    if (plant_ok) compute_control();
    const double compute = monotonic_seconds() - c0;
    compute_.add(compute);
    if (emulation_.enabled() && emulation_.limit() != EmulationLimit::None) {
      end(RunStatus::SafetyStop, emulation_.limit_message(state_.t - t_robot_start_));
      break;
    }
    if (!plant_ok || !ctrl_.valid) {
      end(RunStatus::ControllerFault,
          !plant_ok ? "model plant rejected the measurement (non-finite joints or time step)"
                    : "control law produced non-finite velocities");
      break;
    }

    const std::uint32_t faults = send_command();
    log_cycle(dt, compute, faults);
    if (cycle_ == cycles_) break;
    // A capture that has come to rest (done, or stopped after an abort) ends the run.
    if (capture_.finished()) {
      end(RunStatus::Completed, std::string("capture ") + to_string(capture_.phase()) +
                                    (capture_.abort_reason() == CaptureAbort::None
                                         ? std::string()
                                         : std::string(": ") + to_string(capture_.abort_reason())));
      break;
    }
    pacer_.wait();
    if (opt_.progress != nullptr)
      opt_.progress->store(static_cast<double>(cycle_) / static_cast<double>(cycles_),
                           std::memory_order_relaxed);
  }
  robot_.stop();
  if (opt_.progress != nullptr) opt_.progress->store(1.0, std::memory_order_relaxed);
  summarise(wall_start);
  return summary_;
}

bool HilLoop::read_robot() {
  const RobotStatus rs = robot_.read(state_);
  if (rs == RobotStatus::Ok) return true;
  // A signal ends a blocking read() early (the FRI client polls the same flag).
  if (interrupted()) {
    end(RunStatus::Interrupted, "interrupted by the user");
  } else {
    end(status_of(rs), robot_.error());
  }
  return false;
}

bool HilLoop::trajectory_starts_here() {
  // The mode commands the trajectory's velocity from wherever the robot is: a robot elsewhere
  // (a real one not moved to the start, a test-bed started at another pose) would play it
  // shifted, outside the limits and clearances it was designed in.
  constexpr double kDeg = std::numbers::pi / 180.0;
  constexpr double kStartToleranceRad = 1.0 * kDeg;
  sc_.trajectory.position(0.0, q_now_);
  const int n = sc_.system.arm.n;
  int worst = 0;
  for (int i = 1; i < n; ++i)
    if (std::abs(state_.theta_measured[i] - q_now_[i]) > std::abs(state_.theta_measured[worst] - q_now_[worst]))
      worst = i;
  const double off = std::abs(state_.theta_measured[worst] - q_now_[worst]);
  if (off <= kStartToleranceRad) return true;
  char num[32];
  const auto deg = [&](const VectorJ& q) {
    std::string t = "[";
    for (int i = 0; i < n; ++i) {
      std::snprintf(num, sizeof num, "%s%.2f", i ? ", " : "", q[i] / kDeg);
      t += num;
    }
    return t + "]";
  };
  std::snprintf(num, sizeof num, "%.2f", off / kDeg);
  end(RunStatus::ControllerFault,
      "joint trajectory: the robot is at " + deg(state_.theta_measured) + " deg, the trajectory starts at " +
          deg(q_now_) + " deg (joint " + std::to_string(worst + 1) + " off by " + num +
          " deg, tolerance 1 deg): move the robot to the trajectory's start first; nothing was commanded");
  return false;
}

bool HilLoop::update_plant(double dt) {
  if (emulation_.enabled()) {
    // The plant shows the emulated arm (eq. 4), not the measured one.
    const VectorV& q_v = emulation_.q_v();
    plant_.set_state(emulation_.satellite(), emulation_.theta(), q_v.tail(sc_.system.arm.n),
                     q_v.head<3>(), q_v.segment<3>(3));
    return cycle_ == 0 || (std::isfinite(dt) && dt > 0.0);
  }
  return cycle_ == 0 || plant_.update(state_.theta_measured, dt);
}

void HilLoop::compute_control() {
  if (sc_.trajectory.enabled) {
    // Joint-trajectory mode: the mean velocity of the given trajectory over the next period.
    sc_.trajectory.position(static_cast<double>(cycle_) * period_, q_now_);
    sc_.trajectory.position(static_cast<double>(cycle_ + 1) * period_, q_next_);
    ctrl_.dtheta_desired = (q_next_ - q_now_) / period_;
    ctrl_.valid = ctrl_.dtheta_desired.allFinite();
    ctrl_.velocity_limited = false;
    ctrl_.joint_limit_active = false;
    return;
  }
  const auto e = static_cast<std::size_t>(ee_logged_);
  if (emulation_.enabled()) {
    // The emulation's space controller acts on the emulated arm; the robot follows it.
    emulation_.step(state_, targets_[e], ctrl_);
    if (emulation_.mockup().enabled()) {
      const MockupMotion& m = emulation_.mockup().sent();
      robot_.move_mockup(m.R, m.r, m.v, m.w);
    }
    emulation_observer_min_ = std::min(emulation_observer_min_, emulation_.cycle().observer);
    const ModelPlantOutput& po = plant_.output();
    ctrl_.error.head<3>() = targets_[e].r_ee_des_ine - po.ee[e].r_ee_ine;
    ctrl_.error.tail<3>() = rotation_vector(targets_[e].R_ine_ee_des * po.ee[e].R_ine_ee.transpose());
    return;
  }
  bool track = true;
  if (capture_.enabled()) {
    track = capture_.before_control(state_.t - t_robot_start_, state_.theta_measured, plant_,
                                    targets_[e], twist_ff_[e], pose_for_law_);
  }
  // After a grasp the plant has changed: read it only now.
  const ModelPlantOutput& po = plant_.output();
  for (int k = 0; k < sc_.system.arm.n_ee; ++k) {
    const auto kk = static_cast<std::size_t>(k);
    targets_[kk].twist_ff_ine = twist_ff_[kk] - po.ee_twist_drift_ine[kk];
  }
  if (track) {
    // A capture's end effector at its predicted pose, with the plant's J_d of now (after a
    // grasp: of the changed system).
    controller_.update(po.ee, state_.theta_measured, targets_, period_, ctrl_, pose_for_law_);
    if (capture_.enabled()) capture_.after_control(ctrl_, period_);
  } else {
    capture_.stop_command(period_, plant_, ctrl_);
  }
  if (capture_.enabled()) {
    // The robot's scene shows the target where the model has it relative to the arm base.
    const FreeBodyState& tb = capture_.cycle().target;
    Matrix3d R_base_t;
    Vector3d r_t_base;
    target_in_base(sc_.system.satellite, po.satellite, tb.r_ine, tb.q_ine_body.toRotationMatrix(),
                   R_base_t, r_t_base);
    robot_.show_target(R_base_t, r_t_base);
  }
}

std::uint32_t HilLoop::send_command() {
  std::uint32_t faults = 0;
  if (ctrl_.velocity_limited) {
    faults |= kFaultVelocityLimited;
    ++summary_.velocity_limited_cycles;
  }
  if (ctrl_.joint_limit_active) { faults |= kFaultJointLimitMargin; ++summary_.joint_limit_cycles; }
  command_.dtheta_desired = ctrl_.dtheta_desired;
  if (emulation_torque_) command_.tau_feedforward = emulation_torque_->update(emulation_, period_);
  // A write that fails shows at the next read, which ends the run with the robot's reason.
  robot_.write(command_);
  return faults | robot_.flags();
}

void HilLoop::log_cycle(double dt, double compute, std::uint32_t faults) {
  if (!opt_.log || cycle_ % static_cast<std::uint64_t>(std::max(1, sc_.output.log_every)) != 0)
    return;
  CycleInfo c;
  c.cycle = cycle_;
  // The measurement's time on the robot's clock: after an overrunning iteration it is later
  // than cycle x period (the robot kept moving meanwhile).
  c.t = state_.t - t_robot_start_;
  c.period = dt;
  c.compute_time = compute;
  c.wake_lateness = pacer_.last_lateness();
  c.faults = faults;
  c.deadline_misses = static_cast<std::uint32_t>(pacer_.deadline_misses());
  if (capture_.enabled()) store_desired_poses();  // a capture moves its target
  fill_log_record(c, state_, plant_.output(), ctrl_, ee_logged_,
                  targets_[static_cast<std::size_t>(ee_logged_)].r_ee_des_ine, Theta_ee_desired_ine_,
                  record_);
  if (sc_.system.arm.n_ee > 1)
    fill_end_effector_record(plant_.output(), sc_.system.arm.n_ee, r_ees_desired_ine_,
                             Theta_ees_desired_ine_, record_);
  if (capture_.enabled()) fill_capture_record(capture_.cycle(), capture_.abort_reason(), record_);
  if (emulation_.enabled()) {
    fill_emulation_record(emulation_.cycle(), record_);
    // A moving mock-up's box in the target columns (no capture runs beside an emulation).
    if (emulation_.mockup().enabled()) fill_mockup_record(emulation_.mockup().inertial(), record_);
  }
  if (!opt_.log(record_)) ++summary_.log_records_rejected;
}

void HilLoop::store_desired_poses() {
  Theta_ee_desired_ine_ =
      euler_zyx_from_matrix(targets_[static_cast<std::size_t>(ee_logged_)].R_ine_ee_des);
  for (int k = 0; k < sc_.system.arm.n_ee; ++k) {
    const auto kk = static_cast<std::size_t>(k);
    r_ees_desired_ine_[kk] = targets_[kk].r_ee_des_ine;
    Theta_ees_desired_ine_[kk] = euler_zyx_from_matrix(targets_[kk].R_ine_ee_des);
  }
}

void HilLoop::end(RunStatus status, std::string message) {
  summary_.status = status;
  summary_.message = std::move(message);
}

void HilLoop::summarise(double wall_start) {
  const ModelPlantOutput& po = plant_.output();
  const SatellitePose& sat0 = sc_.satellite_initial;
  summary_.cycles = cycle_;
  summary_.simulated_time = static_cast<double>(std::min(cycle_, cycles_)) * period_;
  summary_.wall_time = monotonic_seconds() - wall_start;
  // The worst of the end effectors the task drives.
  summary_.final_position_error = 0.0;
  summary_.final_orientation_error = 0.0;
  for (int t = 0; t < sc_.controller.task_n_ee; ++t) {
    const auto e = static_cast<std::size_t>(sc_.controller.task_ee[static_cast<std::size_t>(t)]);
    summary_.final_position_error = std::max(
        summary_.final_position_error, (targets_[e].r_ee_des_ine - po.ee[e].r_ee_ine).norm());
    summary_.final_orientation_error =
        std::max(summary_.final_orientation_error,
                 rotation_angle(targets_[e].R_ine_ee_des * po.ee[e].R_ine_ee.transpose()));
  }
  summary_.satellite_drift = (po.satellite.r_s_ine - sat0.r_s_ine).norm();
  summary_.satellite_rotation = rotation_angle(po.satellite.R_ine_sat * sat0.R_ine_sat.transpose());
  summary_.compute_p50 = compute_.percentile(0.5);
  summary_.compute_p99 = compute_.percentile(0.99);
  summary_.compute_max = compute_.max();
  const PacingStats p = pacer_.stats();
  summary_.lateness_p50 = p.lateness_p50;
  summary_.lateness_p99 = p.lateness_p99;
  summary_.lateness_max = p.lateness_max;
  summary_.bare_lateness_p50 = p.bare_lateness_p50;
  summary_.bare_lateness_p99 = p.bare_lateness_p99;
  summary_.bare_lateness_max = p.bare_lateness_max;
  summary_.deadline_misses = p.deadline_misses;
  summary_.capture = capture_.finish(plant_);
  if (emulation_.enabled()) {
    summary_.emulation = true;
    summary_.emulation_limit = emulation_.limit();
    summary_.emulation_kinetic_energy = emulation_.kinetic_energy();
    summary_.emulation_observer_min = emulation_observer_min_;
    summary_.emulation_dissipated = emulation_.cycle().dissipated_pc;
    summary_.emulation_momentum_change = emulation_.momentum() - emulation_momentum0_;
    summary_.emulation_saturated_cycles = emulation_.saturated_cycles();
  }
}

RunSummary run_hil_loop(const Scenario& sc, RobotInterface& robot, Pacer& pacer,
                        const LoopOptions& options) {
  const FaultSchedule faults = fault_schedule(sc.faults, sc.control_period);
  const std::uint64_t cycles = loop_cycles(sc.duration, faults.loop_period);
  std::optional<FaultInjectingRobot> faulty;
  if (faults.any()) faulty.emplace(robot, faults, sc.seed, pacer, cycles);
  HilLoop loop(sc, faults.loop_period, faulty ? static_cast<RobotInterface&>(*faulty) : robot,
               pacer, options);
  std::string warning;
  bool realtime = false;
  if (options.realtime) {
    const RealtimeScheduling rt = request_realtime_scheduling();
    realtime = rt.obtained();
    if (!realtime)
      warning = std::string("warning: real-time scheduling not available (") +
                (rt.fifo ? "" : "SCHED_FIFO refused; ") + (rt.locked ? "" : "mlockall refused; ") +
                std::strerror(rt.locked ? rt.fifo_errno : rt.lock_errno) +
                "); running with normal priority";
  }
  RunSummary s = loop.run();
  s.realtime_scheduling = realtime;
  // A run that ends for a reason says that reason; one that completes keeps the warning.
  if (s.message.empty()) s.message = warning;
  if (faulty) {
    s.long_iterations = faulty->counts().long_iterations;
    s.dropped_commands = faulty->counts().dropped_commands;
    s.delayed_commands = faulty->counts().delayed_commands;
  }
  return s;
}

}  // namespace spacehil
