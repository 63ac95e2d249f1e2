#include "spacehil/campaign/run.hpp"

#include <array>
#include <charconv>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <exception>

#include "spacehil/experiment/run_experiment.hpp"
#include "spacehil/io/scenario_yaml.hpp"

namespace spacehil::campaign {
namespace {

const char* status_name(RunStatus s) {
  switch (s) {
    case RunStatus::Completed: return "completed";
    case RunStatus::RobotLost: return "robot_lost";
    case RunStatus::RobotFault: return "robot_fault";
    case RunStatus::ControllerFault: return "controller_fault";
    case RunStatus::Interrupted: return "interrupted";
    case RunStatus::SafetyStop: return "safety_stop";
  }
  return "error";
}

// Outcomes that need the whole trajectory, from the logged records on the loop's thread
// (output.log_every thins them: the time to converge is then known to log_every cycles).
struct Tracker {
  double tol_p, tol_r;
  double t_converged = 0.0;
  bool inside = false, any = false;
  double max_position_error = 0.0;
  void operator()(const LogRecord& r) {
    const double ep = std::sqrt(r.error[0] * r.error[0] + r.error[1] * r.error[1] + r.error[2] * r.error[2]);
    const double er = std::sqrt(r.error[3] * r.error[3] + r.error[4] * r.error[4] + r.error[5] * r.error[5]);
    max_position_error = std::max(max_position_error, ep);
    const bool in = ep <= tol_p && er <= tol_r;
    // The time the error last entered the tolerance and stayed there.
    if (in && (!inside || !any)) t_converged = r.t;
    inside = in;
    any = true;
  }
};

}  // namespace

std::string run_label(std::uint64_t index) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "run_%06llu", static_cast<unsigned long long>(index));
  return buf;
}

std::string format_number(double x) {
  if (std::isnan(x)) return "nan";
  if (std::isinf(x)) return x > 0 ? "inf" : "-inf";
  std::array<char, 64> buf{};
  const auto r = std::to_chars(buf.data(), buf.data() + buf.size(), x);
  return std::string(buf.data(), r.ptr);
}

std::string csv_quote(const std::string& s) {
  if (s.find_first_of(",\"\n\r") == std::string::npos) return s;
  std::string q = "\"";
  for (char ch : s) {
    if (ch == '"') q += '"';
    q += (ch == '\n' || ch == '\r') ? ' ' : ch;
  }
  return q + "\"";
}

std::vector<std::string> csv_split(const std::string& line) {
  std::vector<std::string> out(1);
  bool quoted = false;
  for (std::size_t i = 0; i < line.size(); ++i) {
    const char ch = line[i];
    if (quoted) {
      if (ch == '"' && i + 1 < line.size() && line[i + 1] == '"') {
        out.back() += '"';
        ++i;
      } else if (ch == '"') {
        quoted = false;
      } else {
        out.back() += ch;
      }
    } else if (ch == '"') {
      quoted = true;
    } else if (ch == ',') {
      out.emplace_back();
    } else {
      out.back() += ch;
    }
  }
  return out;
}

void judge(const Campaign& c, RunRecord& rec) {
  rec.ok.clear();
  rec.pass = true;
  for (const auto& k : c.criteria) {
    bool ok;
    if (k.on_status) {
      ok = rec.status == k.status;
    } else {
      const double v = rec.outcomes[static_cast<std::size_t>(k.outcome)];
      ok = !std::isnan(v) && (!k.min || v >= *k.min) && (!k.max || v <= *k.max);
    }
    rec.ok.push_back(ok ? 1 : 0);
    rec.pass = rec.pass && ok;
  }
}

RunRecord execute_run(const Campaign& c, const Design& design, std::uint64_t index,
                      const RunOptions& o) {
  const auto t0 = std::chrono::steady_clock::now();
  RunRecord rec;
  rec.index = index;
  const RunInput in = run_input(c, design, index);
  rec.seed = in.seed;
  rec.inputs = in.values;
  auto finish = [&] {
    rec.wall_time = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    judge(c, rec);
    return rec;
  };
  Scenario sc;
  try {
    sc = run_scenario(c, in);
  } catch (const io::ScenarioError& e) {
    rec.status = "invalid_scenario";
    rec.reason = (e.key().empty() ? std::string() : e.key() + ": ") + e.reason();
    return finish();
  } catch (const std::exception& e) {
    rec.status = "invalid_scenario";
    rec.reason = e.what();
    return finish();
  }
  sc.name = run_label(index);
  if (o.write_log) sc.output.directory = o.log_dir;

  Tracker tracker{c.converged_position_m, c.converged_orientation_rad};
  ExperimentOptions eo;
  eo.write_log = o.write_log;
  eo.interrupt = o.interrupt;
  if (c.trajectory_outcomes) eo.observe = [&tracker](const LogRecord& r) { tracker(r); };
  ExperimentResult res;
  try {
    res = run_experiment(sc, eo);
  } catch (const std::exception& e) {
    rec.status = "error";
    rec.reason = e.what();
    return finish();
  } catch (...) {
    rec.status = "error";
    rec.reason = "unknown exception";
    return finish();
  }
  const RunSummary& s = res.summary;
  rec.status = status_name(s.status);
  rec.reason = s.message;
  if (s.status == RunStatus::Interrupted) {
    if (o.timed_out != nullptr && *o.timed_out) {
      rec.status = "timeout";
      rec.reason = "wall time beyond time_limit_s (" + format_number(c.time_limit_s) + " s)";
    } else {
      rec.interrupted = true;
    }
  }
  if (!res.log_path.empty()) rec.log_path = res.log_path;
  if (!res.log_ok) rec.reason += (rec.reason.empty() ? "" : "; ") + std::string("log: ") + res.log_error;
  auto set = [&](Outcome oc, double v) { rec.outcomes[static_cast<std::size_t>(oc)] = v; };
  set(Outcome::FinalPositionError, s.final_position_error);
  set(Outcome::FinalOrientationError, s.final_orientation_error);
  if (c.trajectory_outcomes) {
    set(Outcome::TimeToConverge, tracker.any && tracker.inside ? tracker.t_converged : HUGE_VAL);
    set(Outcome::MaxPositionError, tracker.max_position_error);
  }
  set(Outcome::SatelliteDrift, s.satellite_drift);
  set(Outcome::SatelliteRotation, s.satellite_rotation);
  set(Outcome::VelocityLimitedCycles, static_cast<double>(s.velocity_limited_cycles));
  set(Outcome::JointLimitCycles, static_cast<double>(s.joint_limit_cycles));
  set(Outcome::LongIterations, static_cast<double>(s.long_iterations));
  set(Outcome::DroppedCommands, static_cast<double>(s.dropped_commands));
  set(Outcome::DelayedCommands, static_cast<double>(s.delayed_commands));
  set(Outcome::Cycles, static_cast<double>(s.cycles));
  set(Outcome::SimulatedTime, s.simulated_time);
  if (s.capture.enabled) {
    set(Outcome::CaptureSuccess, s.capture.success ? 1.0 : 0.0);
    set(Outcome::TimeToGrasp, s.capture.time_to_grasp);
    // The target's rate relative to the servicer once grasped; the whole stack's otherwise.
    set(Outcome::ResidualRate, s.capture.grasped ? s.capture.residual_relative_rate
                                                 : HUGE_VAL);
    set(Outcome::AttitudeExcursion, s.capture.attitude_excursion);
    set(Outcome::DetumbleTorqueRatio, s.capture.detumble_torque_ratio);
  }
  return finish();
}

std::string csv_header(const Campaign& c) {
  std::string h = "index,seed";
  for (const auto& k : c.input_columns) h += "," + csv_quote(k);
  h += ",status,reason";
  for (int i = 0; i < kOutcomeCount; ++i) h += std::string(",") + outcome_name(static_cast<Outcome>(i));
  for (const auto& k : c.criteria) h += "," + k.column;
  return h + ",pass";
}

std::string csv_row(const Campaign& c, const RunRecord& r) {
  std::string s = std::to_string(r.index) + "," + std::to_string(r.seed);
  for (double v : r.inputs) s += "," + format_number(v);
  s += "," + r.status + "," + csv_quote(r.reason);
  for (double v : r.outcomes) s += "," + format_number(v);
  for (std::size_t i = 0; i < c.criteria.size(); ++i) s += r.ok.size() > i && r.ok[i] ? ",1" : ",0";
  return s + (r.pass ? ",1" : ",0");
}

}  // namespace spacehil::campaign
