#pragma once
// `spacehil render RUN.h5 --out DIR [--times 0,6.6,13.3,20] [--width W --height H]
//  [--scene both|testbed|satellite] [--video FILE.mp4 --fps 25]`: the paper's figure 7 (camera
// frames of the robot during the experiment), rendered offscreen by MuJoCo from the run log.
//
// The files written to DIR (figure 7 per time and scene, and the composite), the interpolation
// and the fixed camera are render_run()'s (spacehil/mujoco/render_run.hpp). --video renders the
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
  std::vector<double> times{0.0, 6.6, 13.3, 20.0};  // s, the paper's figure 7
  int width = 640;
  int height = 480;
  std::string scene = "both";  // both | testbed | satellite
  std::string video_path;      // empty: no video
  double fps = 25.0;
  bool quiet = false;  // no progress bar
};

CLI::App* add_render_command(CLI::App& app, RenderCommandOptions& opts, std::ostream& out,
                             std::ostream& err);
void run_render_command(const RenderCommandOptions& opts, std::ostream& out, std::ostream& err);

}  // namespace spacehil::app
