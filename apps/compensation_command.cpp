#include "compensation_command.hpp"

#include <filesystem>

#include "model_command.hpp"  // UsageError
#include "report_command.hpp"
#include "run_command.hpp"    // RunFailure
#include "spacehil/io/run_log_reader.hpp"
#include "spacehil/io/scenario_yaml.hpp"
#include "spacehil/io/urdf.hpp"
#include "spacehil/validation/compensation_quality.hpp"

namespace spacehil::app {
namespace fs = std::filesystem;

namespace {

validation::CompensationQuality quality_of(const std::string& path, const CompensationCommandOptions& o) {
  io::RunLog log;
  Scenario sc;
  try {
    log = io::read_run_log(path);
    if (log.scenario_yaml.empty()) throw UsageError(path + ": the log holds no scenario (attribute scenario_yaml)");
    sc = io::load_scenario_string(log.scenario_yaml, path + " (embedded scenario)");
  } catch (const io::RunLogError& e) {
    throw UsageError(e.what());
  } catch (const io::ScenarioError& e) {
    throw UsageError(e.what());
  }
  if (!sc.emulation.enabled) throw UsageError(path + ": not an emulation run (its scenario has no emulation: section)");
  std::vector<std::pair<std::string, Arm>> extra;
  for (const std::string& model : o.models) {
    try {
      extra.emplace_back(fs::path(model).filename().string(),
                         io::arm_from_urdf_file(model, o.base_link, o.tip_link.empty() ? sc.system.arm.end_effectors[0].name : o.tip_link));
    } catch (const std::exception& e) {
      throw UsageError(std::string("--model: ") + e.what());
    }
  }
  try {
    return validation::compensation_quality(log, sc, extra);
  } catch (const std::invalid_argument& e) {
    throw UsageError(e.what());
  }
}

}  // namespace

std::string run_compensation_command(const CompensationCommandOptions& o, std::ostream& out, std::ostream& err) {
  (void)err;
  if (o.logs.empty()) throw UsageError("compensation: no run log given");
  validation::CompensationQuality q;
  for (const std::string& path : o.logs) {
    try {
      validation::append(q, quality_of(path, o));
    } catch (const std::invalid_argument& e) {
      throw UsageError(path + ": " + e.what());
    }
  }
  const fs::path logp(o.logs.front());
  const fs::path dir = o.out_dir.empty() ? logp.parent_path() / (logp.stem().string() + "_compensation") : fs::path(o.out_dir);
  std::error_code ec;
  fs::create_directories(dir, ec);
  if (ec || !fs::is_directory(dir)) throw UsageError("--out: cannot create directory '" + dir.string() + "'");
  const std::string json = (dir / "compensation.json").string();
  validation::write_compensation_json(q, json);
  out << validation::compensation_table(q);
  out << "compensation: " << json << '\n';
  out.flush();
  if (!o.no_figure) {
    const int rc = run_python(report_python_dir(), {"--compensation", json, "--out", dir.string(), "--quiet"},
                              "spacehil_report.emulation");
    if (rc != 0) throw RunFailure("compensation: /usr/bin/python3 -m spacehil_report.emulation exited with " + std::to_string(rc), 1);
    out << "figure: " << (dir / "compensation.png").string() << '\n';
  }
  return json;
}

CLI::App* add_compensation_command(CLI::App& app, CompensationCommandOptions& o, std::ostream& out, std::ostream& err) {
  auto* cmd = app.add_subcommand(
      "compensation",
      "gravity-compensation quality of an emulation run: the external torque estimate with the model in use, the "
      "emulated arm's own and given URDFs (e.g. identified), per joint at rest and in slow motion");
  cmd->add_option("logs", o.logs, "run logs of emulation runs of one robot (.h5; their samples pooled, e.g. one at rest "
                                  "and one in motion)")
      ->required()
      ->type_name("RUN.h5 ...");
  cmd->add_option("--model", o.models, "another model of the robot (URDF, e.g. from spacehil identify); repeatable")
      ->type_name("FILE.urdf");
  cmd->add_option("--base-link", o.base_link, "the models' base link (default base_link)");
  cmd->add_option("--tip-link", o.tip_link, "the models' tip link (default: the robot's end effector)");
  cmd->add_option("--out", o.out_dir, "output directory (default: <stem>_compensation next to the log)");
  cmd->add_flag("--no-figure", o.no_figure, "the table and compensation.json only");
  cmd->footer("Exit codes: 0 ok, 2 bad input (the message names the file), 1 unexpected failure.");
  cmd->callback([&o, &out, &err] { run_compensation_command(o, out, err); });
  return cmd;
}

}  // namespace spacehil::app
