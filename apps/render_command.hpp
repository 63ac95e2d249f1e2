#pragma once
// `spacehil render RUN.h5 --out DIR [--times 0,6.6,13.3,20] [--width W --height H]
//  [--scene both|testbed|satellite] [--video FILE.mp4 --fps 25]`: the paper's figure 7 (camera
// frames of the robot during the experiment), rendered offscreen by MuJoCo from the run log.
//
// Writes to DIR, per requested time t and scene:
//   fig07_testbed_tTT.T.png    the virtual test-bed (fixed-base arm, floor) at the measured
//                              joint angles theta_measured(t);
//   fig07_satellite_tTT.T.png  the model plant's free-floating satellite + arm at the logged
//                              satellite pose (r_s_ine, q_ine_sat) and the same joint angles,
//                              with a translucent ghost of the satellite at t = start;
//   fig07.png                  all frames in one image: one row per scene, one column per time
//                              (the paper's figure 7 is the test-bed row).
// TT.T is the time with one decimal (three when a requested time needs them). Values between
// log records are interpolated linearly (the quaternion normalised). The camera is fixed for
// the whole run and framed so the robot stays in view over the whole log.
// --video renders the whole log at --fps (the scenes side by side) and pipes the frames to
// ffmpeg (H.264, yuv420p); a progress bar is shown on a terminal.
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
