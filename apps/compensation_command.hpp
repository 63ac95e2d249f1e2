#pragma once
// `spacehil compensation RUN.h5 [RUN2.h5 ...] [--model FILE.urdf ...] [--out DIR]`: the gravity-compensation
// quality of an emulation run (docs/emulation.md): the external torque estimate recomputed
// from the log with the model the run used, the emulated arm's own and any given URDF (an
// identified one), per joint at rest and in slow motion; a table on stdout,
// DIR/compensation.json and the figure DIR/compensation.png/.svg.
#include <CLI/CLI.hpp>
#include <ostream>
#include <string>
#include <vector>

namespace spacehil::app {

struct CompensationCommandOptions {
  std::vector<std::string> logs;    // one or more runs of the same robot (their samples pooled)
  std::vector<std::string> models;  // URDF files
  std::string base_link = "base_link";
  std::string tip_link;             // default: the robot's end effector
  std::string out_dir;              // default: <log dir>/<stem>_compensation
  bool no_figure = false;
};

CLI::App* add_compensation_command(CLI::App& app, CompensationCommandOptions& opts, std::ostream& out,
                                   std::ostream& err);
// Writes DIR/compensation.json (and the figure unless no_figure); returns the JSON's path.
// Bad input throws UsageError (exit 2).
std::string run_compensation_command(const CompensationCommandOptions& opts, std::ostream& out, std::ostream& err);

}  // namespace spacehil::app
