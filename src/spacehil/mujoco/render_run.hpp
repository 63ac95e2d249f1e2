#pragma once
// Camera frames of a whole run, rendered offscreen from its run log (the paper's figure 7), and
// optionally a video of the whole log: the work behind `spacehil render`.
//
// Writes to out_dir, per requested time t and scene:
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
// A video renders the whole log at fps (the scenes side by side) and pipes the frames to
// ffmpeg (H.264, yuv420p): $SPACEHIL_FFMPEG if set, else the first `ffmpeg` on PATH.
//
// Messages name the request's fields by the `spacehil render` options they come from (--times,
// --out, --video, --fps), so that the command passes them on as they are.
#include <cstddef>
#include <functional>
#include <stdexcept>
#include <string>
#include <vector>

#include "spacehil/mujoco/render.hpp"

namespace spacehil::mujoco {

// Bad input: an unreadable or non-run-log file, a log without the needed datasets or with no
// records, a time outside the log (the message gives the log's range) or given twice, an
// output directory that cannot be created, ffmpeg not found. All but a zero satellite
// quaternion are found before any file is written.
class RunRenderInputError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

struct RunRenderRequest {
  std::string log_path;       // run log (.h5)
  std::string out_dir;        // created if needed
  std::vector<double> times;  // s, frame times inside the log, at least one
  bool testbed = true;        // scenes to draw (at least one), in this row order
  bool satellite = true;
  RenderOptions frame;     // size and quality of one scene's frame
  std::string video_path;  // empty: no video
  double fps = 25.0;       // video frame rate, (0, 240]
};

struct RunRenderResult {
  double log_start = 0.0, log_end = 0.0;  // s, the log's time range
  std::vector<std::string> scenes;        // "testbed", "satellite": the rows, as in file names
  // The PNGs: per time, one per scene, then the composite.
  std::vector<std::string> figure_files;
  // The video (none: 0 frames): frames of width x height (the scenes side by side) and the
  // wall time spent rendering and encoding them.
  std::size_t video_frames = 0;
  int video_width = 0, video_height = 0;
  double video_wall_s = 0.0;
};

// Called while render_run works; each may be left empty.
struct RunRenderProgress {
  std::function<void(const std::string& warning)> log_warning;  // as the log is read
  // The figure's files are written (the video's fields are still 0).
  std::function<void(const RunRenderResult& figure)> figure_written;
  std::function<void(std::size_t done, std::size_t frames)> video_frame;  // after each frame
};

// Renders the figure and the video of `request`. Throws RunRenderInputError for bad input,
// RenderError when rendering (no OpenGL context), writing a PNG or ffmpeg fails, and
// std::invalid_argument (SceneRenderer) for a logged value that is not finite.
RunRenderResult render_run(const RunRenderRequest& request, const RunRenderProgress& progress = {});

// `seconds` with `decimals` decimals, as the frames' labels and the messages write times.
std::string seconds_text(double seconds, int decimals);

}  // namespace spacehil::mujoco
