#include "spacehil/experiment/run_experiment.hpp"

#include <sys/statvfs.h>

#include <algorithm>
#include <cerrno>
#include <cstring>
#include <filesystem>
#include <iomanip>
#include <sstream>

#include "spacehil/io/run_log.hpp"
#include "spacehil/io/scenario_yaml.hpp"
#include "spacehil/runtime/fault_injection.hpp"

namespace spacehil {
namespace {

std::string megabytes(std::uint64_t bytes) {
  std::ostringstream os;
  os << std::fixed << std::setprecision(1) << static_cast<double>(bytes) / 1e6 << " MB";
  return os.str();
}

io::RunLogAttributes log_attributes(const Scenario& sc, const ExperimentOptions& o,
                                    const RobotUnderTest& r) {
  io::RunLogAttributes attrs;
  attrs.scenario_name = sc.name;
  attrs.scenario_yaml = io::scenario_to_yaml(sc);
  attrs.strings["robot"] = sc.robot;
  attrs.strings["testbed"] = r.robot->name();
  attrs.strings["scenario_source"] = sc.source;
  const Arm& arm = sc.system.arm;
  if (arm.n_ee > 1) {
    for (int k = 0; k < arm.n_ee; ++k)
      attrs.end_effectors.push_back(arm.end_effectors[static_cast<std::size_t>(k)].name);
  }
  // Whose pose r_ee_ine and its kin hold: the controller task's first end effector.
  attrs.strings["logged_end_effector"] =
      arm.end_effectors[static_cast<std::size_t>(sc.controller.task_ee[0])].name;
  attrs.numbers["control_period"] = sc.control_period;
  attrs.numbers["duration"] = sc.duration;
  attrs.numbers["seed"] = static_cast<double>(sc.seed);
  attrs.numbers["realtime"] = o.realtime ? 1.0 : 0.0;
  attrs.strings["robot_link"] = o.robot.fri ? o.robot.text : "simulated";
  // The map toward the robot controller (docs/conventions.md): which model joint (1-based) each
  // controller axis reads, and the sign of each model joint.
  std::string order, signs;
  for (int k = 0; k < arm.n; ++k) {
    order += (k ? "," : "") + std::to_string(arm.controller_joint_order[static_cast<std::size_t>(k)] + 1);
    signs += (k ? "," : "") + std::string(arm.controller_joint_sign[static_cast<std::size_t>(k)] < 0 ? "-1" : "1");
  }
  attrs.strings["controller_joint_order"] = order;
  attrs.strings["controller_joint_sign"] = signs;
  if (r.fri != nullptr) {
    attrs.numbers["fri_send_period_ms"] = sc.fri.send_period_ms;
    attrs.numbers["fri_receive_multiplier"] = sc.fri.receive_multiplier;
    attrs.numbers["fri_client_port"] = r.fri->local_port();
  }
  return attrs;
}

}  // namespace

std::map<std::string, double> summary_attributes(const RunSummary& s, const FriStats* fri) {
  std::map<std::string, double> m{
      {"final_position_error", s.final_position_error},
      {"final_orientation_error", s.final_orientation_error},
      {"satellite_drift", s.satellite_drift},
      {"satellite_rotation", s.satellite_rotation},
      {"compute_p50", s.compute_p50},
      {"compute_p99", s.compute_p99},
      {"compute_max", s.compute_max},
      {"lateness_p99", s.lateness_p99},
      {"bare_lateness_p99", s.bare_lateness_p99},
      {"deadline_misses", static_cast<double>(s.deadline_misses)},
      {"cycles", static_cast<double>(s.cycles)},
      {"status", static_cast<double>(static_cast<int>(s.status))},
  };
  if (s.capture.enabled) {
    const CaptureOutcome& c = s.capture;
    m["capture_success"] = c.success ? 1.0 : 0.0;
    m["capture_grasped"] = c.grasped ? 1.0 : 0.0;
    m["capture_final_phase"] = static_cast<double>(c.final_phase);
    m["capture_abort_reason"] = static_cast<double>(c.abort_reason);
    m["capture_time_to_grasp"] = c.time_to_grasp;
    m["capture_time_to_done"] = c.time_to_done;
    m["capture_residual_relative_rate"] = c.residual_relative_rate;
    m["capture_residual_stack_rate"] = c.residual_stack_rate;
    m["capture_attitude_excursion"] = c.attitude_excursion;
    m["capture_max_tracking_error"] = c.max_tracking_error;
    m["capture_rms_tracking_error"] = c.rms_tracking_error;
    m["capture_energy_before"] = c.energy_before;
    m["capture_energy_after"] = c.energy_after;
    m["capture_detumble_torque_ratio"] = c.detumble_torque_ratio;
    m["capture_detumble_limited_cycles"] = static_cast<double>(c.detumble_limited_cycles);
    const Vector6d& hb = c.momentum_before;
    const Vector6d& ha = c.momentum_after;
    m["capture_momentum_change"] =
        hb.norm() > 0.0 ? (ha - hb).norm() / hb.norm() : (ha - hb).norm();
  }
  if (s.emulation) {
    m["emulation_limit"] = static_cast<double>(s.emulation_limit);
    m["emulation_kinetic_energy"] = s.emulation_kinetic_energy;
    m["emulation_observer_min"] = s.emulation_observer_min;
    m["emulation_dissipated"] = s.emulation_dissipated;
    m["emulation_momentum_change"] = s.emulation_momentum_change.norm();
    m["emulation_saturated_cycles"] = static_cast<double>(s.emulation_saturated_cycles);
  }
  if (fri != nullptr) {
    const FriStats& st = *fri;
    m["fri_monitoring_received"] = static_cast<double>(st.monitoring_received);
    m["fri_commands_sent"] = static_cast<double>(st.commands_sent);
    m["fri_foreign_dropped"] = static_cast<double>(st.foreign_dropped);
    m["fri_invalid_dropped"] = static_cast<double>(st.invalid_dropped);
    m["fri_stale_skipped"] = static_cast<double>(st.stale_skipped);
    m["fri_answers_without_write"] = static_cast<double>(st.answers_without_write);
    m["fri_send_errors"] = static_cast<double>(st.send_errors);
    m["fri_states_visited"] = static_cast<double>(st.states_visited);
    m["fri_velocity_clamped"] = static_cast<double>(st.velocity_clamped);
    m["fri_position_clamped"] = static_cast<double>(st.position_clamped);
    static const char* q_names[] = {"poor", "fair", "good", "excellent"};
    for (std::size_t q = 0; q < 4; ++q)
      m[std::string("fri_commanding_quality_") + q_names[q]] =
          static_cast<double>(st.commanding_quality[q]);
  }
  return m;
}

LogSpace check_log_space(const Scenario& sc) {
  LogSpace s;
  const double period = fault_schedule(sc.faults, sc.control_period).loop_period;
  s.records = loop_cycles(sc.duration, period) /
                  static_cast<std::uint64_t>(std::max(1, sc.output.log_every)) + 1;
  s.estimated_bytes = s.records * io::log_record_bytes(sc.system.arm.n, true, sc.system.arm.n_ee);
  struct statvfs fs {};
  if (::statvfs(sc.output.directory.c_str(), &fs) != 0)
    throw ExperimentSetupError("cannot ask the file system of '" + sc.output.directory +
                               "' for its free space: " + std::strerror(errno));
  s.free_bytes = static_cast<std::uint64_t>(fs.f_bavail) * fs.f_frsize;
  const std::string sizes = "the log of " + std::to_string(s.records) + " records takes up to " +
                            megabytes(s.estimated_bytes) + " (about half compressed), and '" +
                            sc.output.directory + "' has " + megabytes(s.free_bytes) + " free";
  if (s.free_bytes < s.estimated_bytes / 2)
    throw ExperimentSetupError("not enough space for the run's log: " + sizes +
                               "; free space, shorten duration_s or set output.log_every");
  if (s.free_bytes < s.estimated_bytes) s.warning = "the log may not fit: " + sizes;
  return s;
}

ExperimentResult run_experiment(const Scenario& sc, const ExperimentOptions& o) {
  ExperimentResult res;
  if (o.write_log) {
    std::error_code ec;
    std::filesystem::create_directories(sc.output.directory, ec);
    if (ec)
      throw ExperimentSetupError("cannot create output directory '" + sc.output.directory +
                                 "': " + ec.message());
    res.log_space = check_log_space(sc);
    if (!res.log_space.warning.empty() && o.warn) o.warn(res.log_space.warning);
    res.log_path = (std::filesystem::path(sc.output.directory) / (sc.name + ".h5")).string();
  }

  RobotUnderTest robot;
  if (o.robot.fri) {
    try {
      robot = make_robot(sc, o.robot, o.realtime, o.interrupt);
    } catch (const std::invalid_argument& e) {
      throw ExperimentSetupError(e.what());
    } catch (const std::runtime_error& e) {
      throw ExperimentSetupError(e.what());
    }
  } else {
    try {
      robot = make_robot(sc, o.robot, o.realtime, o.interrupt);
    } catch (const std::invalid_argument& e) {
      throw ExperimentSetupError(e.what());  // a scenario the simulated robot cannot run
    }
  }
  res.robot_name = robot.robot->name();

  std::optional<io::RunLogWriter> log;
  if (o.write_log) {
    io::RunLogOptions log_options;
    log_options.chunk_records = io::run_log_chunk_records(
        fault_schedule(sc.faults, sc.control_period).loop_period * std::max(1, sc.output.log_every),
        log_options.flush_interval);
    log.emplace(res.log_path, sc.system.arm.n, log_attributes(sc, o, robot), log_options);
    if (!log->healthy())
      throw ExperimentSetupError("cannot write the log '" + res.log_path + "': " + log->error());
  }

  LoopOptions lo;
  lo.realtime = o.realtime;
  lo.interrupt = o.interrupt;
  lo.progress = o.progress;
  // Back-pressure. In real time (wall clock or a robot's messages) the loop never waits for
  // the log: a full queue (65 536 records, 65 s of writer stall at 1 kHz) drops the record,
  // counts it (summary, dropped_count) and the reader says so. In simulated time no deadline is
  // at stake and the loop outruns any writer: it waits for space, so the log is complete.
  const bool simulated_time = !o.realtime && !o.robot.fri;
  auto push = [&log, simulated_time](const LogRecord& r) {
    return simulated_time ? log->push_wait(r) : log->push(r);
  };
  if (log && o.observe)
    lo.log = [&push, &o](const LogRecord& r) {
      o.observe(r);
      return push(r);
    };
  else if (log)
    lo.log = [&push](const LogRecord& r) { return push(r); };
  else if (o.observe)
    lo.log = [&o](const LogRecord& r) {
      o.observe(r);
      return true;
    };
  res.summary = run_hil_loop(sc, *robot.robot, *robot.pacer, lo);

  if (robot.fri != nullptr) res.fri = robot.fri->stats();
  if (log) {
    res.log_ok = log->close(summary_attributes(res.summary, res.fri ? &*res.fri : nullptr));
    res.log_records_written = log->written();
    res.log_records_dropped = log->dropped();
    res.log_writer_cpu_seconds = log->writer_cpu_seconds();
    if (!res.log_ok) res.log_error = log->error();
  }
  return res;
}

}  // namespace spacehil
