#pragma once
// `spacehil report RUN.h5 [--out DIR]`: the paper's figures 7-17 and one HTML page for a run.
// Validates the run first when RUN.validation.h5 is missing or older than the log, renders the
// figure-7 frames of the test-bed offscreen (MuJoCo + OSMesa), then draws figures 8-17 and
// writes DIR/index.html with python/spacehil_report (matplotlib, run by /usr/bin/python3).
// `spacehil report CAMPAIGN_DIR[/campaign.h5] [--out DIR]`: the campaign's page instead
// (spacehil_report.campaign_report; default DIR: CAMPAIGN_DIR/campaign_report).
#include <CLI/CLI.hpp>
#include <ostream>
#include <string>
#include <vector>

namespace spacehil::app {

struct ReportCommandOptions {
  std::string log_path;
  std::string out_dir;     // default: <log dir>/<stem>_report
  bool revalidate = false;
  bool no_frames = false;
  std::string video_path;  // optional video of the whole run (ffmpeg)
  bool quiet = false;
  std::vector<std::string> compensation_models;  // an emulation run: more models for its figure
};

CLI::App* add_report_command(CLI::App& app, ReportCommandOptions& opts, std::ostream& out,
                             std::ostream& err);
// Returns the path of index.html.
std::string run_report_command(const ReportCommandOptions& opts, std::ostream& out, std::ostream& err);

// The directory holding the spacehil_report Python package: $SPACEHIL_PYTHON_DIR, else the
// source tree's python/ (compiled in), else <executable dir>/../share/spacehil/python.
std::string report_python_dir();

// /usr/bin/python3 -m <module> ARGS with PYTHONPATH=python_dir; returns its exit status.
int run_python(const std::string& python_dir, const std::vector<std::string>& args,
               const char* module = "spacehil_report");

}  // namespace spacehil::app
