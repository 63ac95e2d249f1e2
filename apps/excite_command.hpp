#pragma once
// `spacehil excite --out EXCITE.yaml [SCENARIO.yaml]`: designs an excitation trajectory for
// identification (issue 16; identification/excitation.hpp) and writes a scenario that plays it
// in the loop's joint-trajectory mode (key `trajectory`) on the scenario's robot: the MuJoCo
// test-bed, or a real iiwa with `spacehil run --robot fri`.
#include <CLI/CLI.hpp>
#include <cstdint>
#include <ostream>
#include <string>

namespace spacehil::app {

struct ExciteCommandOptions {
  std::string scenario_path;  // base scenario (default: the embedded paper scenario)
  std::string out_path;
  double period = 10.0;
  int harmonics = 5;
  double periods = 2.0;
  int restarts = 4;
  int iterations = 30;
  std::uint64_t seed = 1;
  double velocity_scale = 0.6, torque_scale = 0.6, acceleration_max = 3.0, margin_deg = 5.0;
  double floor_z = 0.05;
  double torque_noise = -1.0;  // N m; < 0: keep the scenario's
  bool random_only = false;    // no optimisation (the random start, scaled into the limits)
  bool quiet = false;
};

CLI::App* add_excite_command(CLI::App& app, ExciteCommandOptions& opts, std::ostream& out, std::ostream& err);
void run_excite_command(const ExciteCommandOptions& opts, std::ostream& out, std::ostream& err);

}  // namespace spacehil::app
