#include "excite_command.hpp"

#include <cmath>
#include <cstdio>
#include <fstream>

#include "model_command.hpp"  // UsageError
#include "spacehil/identification/excitation.hpp"
#include "spacehil/io/scenario_yaml.hpp"

namespace spacehil::app {
namespace {

std::string row(const char* name, const VectorJ& v, double scale = 1.0) {
  std::string s = name;
  char buf[32];
  for (Eigen::Index j = 0; j < v.size(); ++j) {
    std::snprintf(buf, sizeof buf, " %8.3f", v[j] * scale);
    s += buf;
  }
  return s + "\n";
}

}  // namespace

void run_excite_command(const ExciteCommandOptions& o, std::ostream& out, std::ostream&) {
  if (o.out_path.empty()) throw UsageError("excite: --out EXCITE.yaml is required");
  if (!(o.period > 0.0) || !(o.periods > 0.0)) throw UsageError("--period and --periods must be positive");
  if (o.harmonics < 1 || o.harmonics > kMaxHarmonics)
    throw UsageError("--harmonics must be 1.." + std::to_string(kMaxHarmonics));
  Scenario sc;
  try {
    sc = o.scenario_path.empty() ? paper_scenario_default() : io::load_scenario_file(o.scenario_path);
  } catch (const std::exception& e) {
    throw UsageError(e.what());
  }
  FixedBaseModel prior;
  prior.arm = sc.system.arm;
  prior.R_ine_base = sc.testbed.R_world_base;
  prior.gravity_ine = sc.testbed.gravity_world;
  identification::ExcitationLimits lim =
      identification::limits_from_model(prior.arm, o.margin_deg, o.velocity_scale, o.acceleration_max, o.torque_scale);
  lim.floor_z = o.floor_z;
  identification::ExcitationOptions eo;
  eo.period = o.period;
  eo.harmonics = o.harmonics;
  eo.restarts = o.random_only ? 1 : std::max(1, o.restarts);
  eo.iterations = o.random_only ? 0 : std::max(0, o.iterations);
  eo.seed = o.seed;
  const identification::ExcitationDesign d = identification::design_excitation(prior, lim, eo);
  if (d.check.violation > 0.0)
    throw UsageError("no trajectory inside the limits was found (worst: " + d.check.worst +
                     "); widen the limits or change --period/--harmonics");
  const identification::FourierTrajectory& tr = d.trajectory;
  sc.trajectory.enabled = true;
  sc.trajectory.period = tr.period;
  sc.trajectory.q0 = tr.q0;
  sc.trajectory.a = tr.a;
  sc.trajectory.b = tr.b;
  VectorJ q0, dq, ddq;
  tr.evaluate(0.0, q0, dq, ddq);
  sc.theta_initial = q0;
  sc.duration = o.periods * o.period;
  if (o.torque_noise >= 0.0) sc.testbed.torque_noise_std = o.torque_noise;
  sc.name = sc.name + "_excitation";
  sc.description = "Excitation trajectory for identification (spacehil excite): " + std::to_string(o.harmonics) +
                   " harmonics of a " + std::to_string(o.period) + " s period, condition number " +
                   std::to_string(d.check.condition_number) + " (random start " +
                   std::to_string(d.random_condition_number) + ")";
  {
    std::ofstream f(o.out_path);
    if (!f) throw UsageError("cannot write '" + o.out_path + "'");
    f << io::scenario_to_yaml(sc);
    if (!f) throw UsageError("cannot write '" + o.out_path + "'");
  }
  // What the file holds must load back (the same checks as spacehil run).
  try {
    (void)io::load_scenario_file(o.out_path);
  } catch (const std::exception& e) {
    throw UsageError(std::string("the written scenario does not load: ") + e.what());
  }
  if (!o.quiet) {
    char buf[200];
    std::snprintf(buf, sizeof buf,
                  "excitation: %d harmonics, period %.3g s x %.3g, condition number %.4g (random start %.4g)\n",
                  o.harmonics, o.period, o.periods, d.check.condition_number, d.random_condition_number);
    out << buf;
    out << "peaks over one period (prior model) and limits, per joint:\n";
    out << row("  q min [deg]     ", d.check.peak_q_min, 180.0 / M_PI) << row("  q_min limit     ", lim.q_min, 180.0 / M_PI);
    out << row("  q max [deg]     ", d.check.peak_q_max, 180.0 / M_PI) << row("  q_max limit     ", lim.q_max, 180.0 / M_PI);
    out << row("  |dq| [rad/s]    ", d.check.peak_dq) << row("  limit           ", lim.dq_max);
    out << row("  |ddq| [rad/s^2] ", d.check.peak_ddq) << row("  limit           ", lim.ddq_max);
    out << row("  |tau| [N m]     ", d.check.peak_tau) << row("  limit           ", lim.tau_max);
    out << "  floor z >= " << lim.floor_z << " m and link-origin clearance >= " << lim.min_clearance
        << " m (joints 3 apart) kept\n";
  }
  out << "scenario: " << o.out_path << '\n';
}

CLI::App* add_excite_command(CLI::App& app, ExciteCommandOptions& o, std::ostream& out, std::ostream& err) {
  auto* cmd = app.add_subcommand(
      "excite",
      "design an excitation trajectory for identification (finite Fourier series per joint, optimised for the "
      "condition number of the base regressor inside position/velocity/acceleration/torque limits, floor and "
      "self-clearance, at rest at start and end); writes a scenario that plays it (joint-trajectory mode)");
  cmd->add_option("scenario", o.scenario_path, "base scenario: robot, mounting, test-bed (default: the paper's)");
  cmd->add_option("--out", o.out_path, "scenario to write")->required()->type_name("EXCITE.yaml");
  cmd->add_option("--period", o.period, "base period of the Fourier series [s] (default 10)");
  cmd->add_option("--harmonics", o.harmonics, "harmonics per joint (default 5)");
  cmd->add_option("--periods", o.periods, "periods to run (the scenario's duration; default 2)");
  cmd->add_option("--restarts", o.restarts, "random starts of the optimisation (default 4)");
  cmd->add_option("--iterations", o.iterations, "pattern-search sweeps per start (default 30)");
  cmd->add_option("--seed", o.seed, "seed of the random starts");
  cmd->add_option("--velocity-scale", o.velocity_scale, "fraction of the velocity limits (default 0.6)");
  cmd->add_option("--torque-scale", o.torque_scale, "fraction of the torque limits (default 0.6)");
  cmd->add_option("--acceleration-max", o.acceleration_max, "joint acceleration limit [rad/s^2] (default 3)");
  cmd->add_option("--margin-deg", o.margin_deg, "margin inside the position limits [deg] (default 5)");
  cmd->add_option("--floor-z", o.floor_z, "lowest height of a link origin above the base [m] (default 0.05)");
  cmd->add_option("--torque-noise", o.torque_noise, "set the test-bed's torque-sensor noise [N m]");
  cmd->add_flag("--random", o.random_only, "no optimisation: a random Fourier trajectory scaled into the limits");
  cmd->add_flag("--quiet", o.quiet, "print only the output path");
  cmd->footer("Exit codes: 0 ok, 2 bad input, 1 unexpected failure.");
  cmd->callback([&o, &out, &err] { run_excite_command(o, out, err); });
  return cmd;
}

}  // namespace spacehil::app
