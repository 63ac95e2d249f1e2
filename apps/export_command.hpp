#pragma once
// `spacehil export RUN.h5 --csv DIR`: a run log (HDF5) as CSV files plus the scenario YAML.
#include <CLI/CLI.hpp>
#include <ostream>
#include <string>

namespace spacehil::app {

struct ExportCommandOptions {
  std::string log_path;  // RUN.h5
  std::string csv_dir;   // DIR
};

// Adds the `export` subcommand to `app`; its callback writes the files and a short report to
// `out` (warnings about an incomplete log to `err`). `opts` must outlive the parse. A missing,
// unreadable or non-run-log file and an output directory that cannot be created throw
// UsageError (exit code 2); the message names the file.
CLI::App* add_export_command(CLI::App& app, ExportCommandOptions& opts, std::ostream& out,
                             std::ostream& err);

void run_export_command(const ExportCommandOptions& opts, std::ostream& out, std::ostream& err);

}  // namespace spacehil::app
