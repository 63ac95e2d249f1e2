#include "export_command.hpp"

#include <filesystem>
#include <system_error>

#include "model_command.hpp"  // UsageError
#include "spacehil/io/run_log_reader.hpp"

namespace spacehil::app {

void run_export_command(const ExportCommandOptions& opts, std::ostream& out, std::ostream& err) {
  io::RunLog log;
  try {
    log = io::read_run_log(opts.log_path);
  } catch (const io::RunLogError& e) {
    throw UsageError(e.what());  // names the file (and the dataset)
  }
  {
    namespace fs = std::filesystem;
    std::error_code ec;
    fs::create_directories(opts.csv_dir, ec);
    if (ec || !fs::is_directory(opts.csv_dir)) {
      throw UsageError("--csv: cannot create directory '" + opts.csv_dir + "'" +
                       (ec ? ": " + ec.message() : ": a file of that name exists"));
    }
  }
  io::export_csv(log, opts.csv_dir);  // I/O errors here are failures (exit 1)
  for (const std::string& w : log.warnings) err << "spacehil: warning: " << w << '\n';
  out << "exported " << log.records << " records of '" << opts.log_path << "' ("
      << (log.complete ? "complete" : "INCOMPLETE") << ", " << log.n_joints << " joints) to '"
      << opts.csv_dir << "':";
  for (const std::string& g : io::csv_group_names()) out << ' ' << g << ".csv";
  out << " attributes.csv scenario.yaml\n";
}

CLI::App* add_export_command(CLI::App& app, ExportCommandOptions& o, std::ostream& out,
                             std::ostream& err) {
  auto* cmd = app.add_subcommand(
      "export",
      "convert a run log (HDF5, written by `spacehil run`) to CSV files: timing, joints, "
      "satellite, end_effector, control (one row per logged cycle, header 'name [unit]'), "
      "attributes.csv and scenario.yaml");
  cmd->add_option("log", o.log_path, "run log file (.h5)")->required()->type_name("RUN.h5");
  cmd->add_option("--csv", o.csv_dir, "output directory (created if needed)")
      ->required()
      ->type_name("DIR");
  cmd->footer(
      "A log whose run crashed or was killed is exported up to its last flush, with a warning. "
      "Exit codes: 0 ok, 2 bad input (the message names the file), 1 unexpected failure.");
  cmd->callback([&o, &out, &err] {
    if (o.log_path.empty()) throw UsageError("export: empty run log file name");
    if (o.csv_dir.empty()) throw UsageError("--csv: empty directory name");
    run_export_command(o, out, err);
  });
  return cmd;
}

}  // namespace spacehil::app
