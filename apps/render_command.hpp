#pragma once
// `spacehil render RUN.h5 --out DIR [--times T,...] [--width W --height H]
//  [--scene both|testbed|satellite] [--video FILE.mp4 --fps 25]`: the paper's figure 7 (camera
// frames of the robot during the experiment), rendered offscreen by MuJoCo from the run log.
//
// The files written to DIR (figure 7 per time and scene, and the composite), the interpolation
// and the fixed camera are render_run()'s (spacehil/mujoco/render_run.hpp). Without --times: the
// paper's 0, 6.6, 13.3 and 20 s, or for a log that ends before 20 s its start, thirds and end
// (figure7_default_times). --video renders the
// whole log at --fps (the scenes side by side) through ffmpeg; a progress bar is shown on a
// terminal.
//
// Exit codes: 0 ok; 2 bad input: an unreadable or non-run-log file, a log without the needed
// datasets or with no records, a time outside the log (the message gives the log's range), an
// output directory that cannot be created, ffmpeg not found; 1 unexpected failure (no OpenGL
// context, ffmpeg failed).
#include <CLI/CLI.hpp>
#include <ostream>
#include <string>
#include <vector>

namespace spacehil::app {

struct RenderCommandOptions {
  std::string log_path;
  std::string out_dir;
  std::vector<double> times;  // s; empty: figure7_default_times(log_path)
  int width = 640;
  int height = 480;
  std::string scene = "both";  // both | testbed | satellite
  std::string video_path;      // empty: no video
  double fps = 25.0;
  bool quiet = false;  // no progress bar
};

// The paper's figure-7 times, clipped to the log: a log that ends before 20 s gets its start,
// thirds and end instead (the paper's times would lie outside it). A log that cannot be read
// gets the paper's times; render_run() then reports what is wrong with it.
std::vector<double> figure7_default_times(const std::string& log_path);

CLI::App* add_render_command(CLI::App& app, RenderCommandOptions& opts, std::ostream& out,
                             std::ostream& err);
void run_render_command(const RenderCommandOptions& opts, std::ostream& out, std::ostream& err);

}  // namespace spacehil::app
