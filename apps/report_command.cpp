#include "report_command.hpp"

#include <sys/wait.h>
#include <unistd.h>

#include <cstdlib>
#include <filesystem>
#include <sstream>

#include "spacehil/campaign/results_h5.hpp"
#include "spacehil/io/run_log_reader.hpp"

#include "compensation_command.hpp"
#include "model_command.hpp"  // UsageError
#include "render_command.hpp"
#include "run_command.hpp"  // RunFailure
#include "spacehil/validation/validate_run.hpp"
#include "validate_command.hpp"

#ifndef SPACEHIL_PYTHON_SOURCE_DIR
#define SPACEHIL_PYTHON_SOURCE_DIR ""
#endif

namespace spacehil::app {
namespace fs = std::filesystem;

std::string report_python_dir() {
  auto has_package = [](const fs::path& d) { return fs::exists(d / "spacehil_report" / "__main__.py"); };
  if (const char* env = std::getenv("SPACEHIL_PYTHON_DIR"); env && *env) {
    if (!has_package(env))
      throw UsageError(std::string("SPACEHIL_PYTHON_DIR='") + env + "' holds no spacehil_report package");
    return env;
  }
  if (has_package(SPACEHIL_PYTHON_SOURCE_DIR)) return SPACEHIL_PYTHON_SOURCE_DIR;
  std::error_code ec;
  const fs::path exe = fs::read_symlink("/proc/self/exe", ec);
  const fs::path share = exe.parent_path().parent_path() / "share" / "spacehil" / "python";
  if (!ec && has_package(share)) return share.string();
  throw UsageError("the report's Python package (spacehil_report) was not found: set SPACEHIL_PYTHON_DIR");
}

int run_python(const std::string& python_dir, const std::vector<std::string>& args, const char* module) {
  const pid_t pid = fork();
  if (pid < 0) throw std::runtime_error("report: cannot fork the Python process");
  if (pid == 0) {
    setenv("PYTHONPATH", python_dir.c_str(), 1);
    setenv("MPLBACKEND", "Agg", 1);
    std::vector<char*> argv;
    static char python[] = "/usr/bin/python3";
    static char m[] = "-m";
    argv.push_back(python);
    argv.push_back(m);
    argv.push_back(const_cast<char*>(module));
    for (const auto& a : args) argv.push_back(const_cast<char*>(a.c_str()));
    argv.push_back(nullptr);
    execv(python, argv.data());
    _exit(127);
  }
  int status = 0;
  while (waitpid(pid, &status, 0) < 0) {
  }
  return WIFEXITED(status) ? WEXITSTATUS(status) : 128 + (WIFSIGNALED(status) ? WTERMSIG(status) : 0);
}

namespace {

// A campaign's page (python/spacehil_report/campaign_report.py): no validation, no frames.
std::string campaign_report(const fs::path& h5, const ReportCommandOptions& o, std::ostream& out) {
  const fs::path dir = o.out_dir.empty() ? h5.parent_path() / "campaign_report" : fs::path(o.out_dir);
  std::error_code ec;
  fs::create_directories(dir, ec);
  if (ec || !fs::is_directory(dir)) throw UsageError("--out: cannot create directory '" + dir.string() + "'");
  const int rc = run_python(report_python_dir(), {"--campaign", h5.string(), "--out", dir.string()},
                            "spacehil_report.campaign_report");
  if (rc == 2) throw UsageError("report: the campaign page could not be made from '" + h5.string() + "' (see above)");
  if (rc != 0) throw RunFailure("report: /usr/bin/python3 -m spacehil_report.campaign_report exited with " + std::to_string(rc), 1);
  const std::string index = (dir / "index.html").string();
  out << "report: " << index << '\n';
  return index;
}

}  // namespace

std::string run_report_command(const ReportCommandOptions& o, std::ostream& out, std::ostream& err) {
  if (!fs::exists(o.log_path)) throw UsageError("'" + o.log_path + "': no such file");
  // A campaign: its folder or its campaign.h5.
  if (fs::is_directory(o.log_path)) {
    const fs::path h5 = fs::path(o.log_path) / "campaign.h5";
    if (!fs::exists(h5))
      throw UsageError("'" + o.log_path + "': a folder without campaign.h5 (give a run log RUN.h5 or a campaign's folder)");
    return campaign_report(h5, o, out);
  }
  if (campaign::is_campaign_h5(o.log_path)) return campaign_report(o.log_path, o, out);
  // An identification's results (spacehil identify): its own page.
  if (o.log_path.size() > 20 && o.log_path.substr(o.log_path.size() - 20) == ".identification.json") {
    const fs::path res(o.log_path);
    const fs::path dir = o.out_dir.empty() ? res.parent_path() / (res.stem().stem().string() + "_identification_report")
                                           : fs::path(o.out_dir);
    std::error_code ec;
    fs::create_directories(dir, ec);
    if (ec || !fs::is_directory(dir)) throw UsageError("--out: cannot create directory '" + dir.string() + "'");
    const int rc = run_python(report_python_dir(), {"--results", res.string(), "--out", dir.string()},
                              "spacehil_report.identification_report");
    if (rc == 2) throw UsageError("report: no identification page could be made from '" + res.string() + "' (see above)");
    if (rc != 0) throw RunFailure("report: /usr/bin/python3 -m spacehil_report.identification_report exited with " + std::to_string(rc), 1);
    const std::string index = (dir / "index.html").string();
    out << "report: " << index << '\n';
    return index;
  }
  const fs::path log(o.log_path);
  const fs::path dir = o.out_dir.empty() ? log.parent_path() / (log.stem().string() + "_report") : fs::path(o.out_dir);
  std::error_code ec;
  fs::create_directories(dir, ec);
  if (ec || !fs::is_directory(dir)) throw UsageError("--out: cannot create directory '" + dir.string() + "'");
  const std::string python_dir = report_python_dir();

  // 1. Validation (sections 4.2-4.3), unless a current one exists.
  const std::string vpath = validation::validation_path_for(o.log_path);
  const bool stale = !fs::exists(vpath) || fs::last_write_time(vpath) < fs::last_write_time(log);
  if (o.revalidate || stale) {
    if (!o.quiet) err << "report: validating " << o.log_path << '\n';
    ValidateCommandOptions vo;
    vo.log_path = o.log_path;
    vo.quiet = true;
    std::ostringstream sink;
    run_validate_command(vo, sink, err);
  }
  // 2. Figure 7: frames of the test-bed (and the model's satellite) at the paper's times.
  std::string frames;
  if (!o.no_frames || !o.video_path.empty()) {
    RenderCommandOptions ro;
    ro.log_path = o.log_path;
    ro.out_dir = (dir / "frames").string();
    ro.video_path = o.video_path;
    ro.quiet = o.quiet;
    // ro.times empty: the paper's times clipped to the log, as `spacehil render` chooses them.
    std::ostringstream sink;
    if (!o.quiet) err << "report: rendering figure 7\n";
    run_render_command(ro, sink, err);
    frames = ro.out_dir;
  }
  // 3. Figures 8-17 and the HTML page; an emulation run's compensation quality with them.
  std::vector<std::string> args = {"--log", o.log_path, "--validation", vpath, "--out", dir.string()};
  if (const io::RunLog head = io::read_run_log(o.log_path, {"t"});
      head.scenario_yaml.find("\nemulation:") != std::string::npos) {
    CompensationCommandOptions co;
    co.logs = {o.log_path};
    co.models = o.compensation_models;
    co.out_dir = dir.string();
    co.no_figure = true;
    std::ostringstream sink;
    try {
      args.push_back("--compensation");
      args.push_back(run_compensation_command(co, sink, err));
    } catch (const UsageError& e) {
      if (!o.compensation_models.empty()) throw;
      args.resize(args.size() - 1);
      if (!o.quiet) err << "report: no gravity-compensation figure: " << e.what() << '\n';
    }
  }
  if (!frames.empty()) {
    args.push_back("--frames");
    args.push_back(frames);
  }
  const int rc = run_python(python_dir, args);
  if (rc == 2) throw UsageError("report: the figures could not be made from '" + o.log_path + "' (see above)");
  if (rc != 0) throw RunFailure("report: /usr/bin/python3 -m spacehil_report exited with " + std::to_string(rc), 1);
  const std::string index = (dir / "index.html").string();
  out << "report: " << index << '\n';
  return index;
}

CLI::App* add_report_command(CLI::App& app, ReportCommandOptions& o, std::ostream& out, std::ostream& err) {
  auto* cmd = app.add_subcommand(
      "report",
      "figures in the spirit of the paper's figures 7-17 (PNG and SVG) and one self-contained HTML "
      "page for a run log (validates the run first if needed), or a campaign's page "
      "(spacehil report DIR/campaign.h5, or DIR)");
  cmd->add_option("log", o.log_path, "run log file (.h5), or a campaign's campaign.h5 or folder")->required()->type_name("RUN.h5|DIR");
  cmd->add_option("--out", o.out_dir, "output directory (default: <stem>_report next to the log)");
  cmd->add_flag("--revalidate", o.revalidate, "validate again even if RUN.validation.h5 is current");
  cmd->add_flag("--no-frames", o.no_frames, "skip the offscreen rendering of figure 7");
  cmd->add_option("--video", o.video_path, "also write a video of the whole run (ffmpeg)");
  cmd->add_option("--compensation-model", o.compensation_models,
                  "an emulation run: another model of the robot for the gravity-compensation figure "
                  "(URDF, e.g. from spacehil identify); repeatable")
      ->type_name("FILE.urdf");
  cmd->add_flag("--quiet", o.quiet, "no progress output");
  cmd->footer("Exit codes: 0 ok, 2 bad input (the message names the file), 1 unexpected failure.");
  cmd->callback([&o, &out, &err] {
    if (o.log_path.empty()) throw UsageError("report: empty run log file name");
    run_report_command(o, out, err);
  });
  return cmd;
}

}  // namespace spacehil::app
