#include "render_command.hpp"

#include <unistd.h>

#include <iomanip>

#include "model_command.hpp"  // UsageError
#include "spacehil/io/run_log_reader.hpp"
#include "spacehil/mujoco/render_run.hpp"

namespace spacehil::app {

std::vector<double> figure7_default_times(const std::string& log_path) {
  const std::vector<double> paper{0.0, 6.6, 13.3, 20.0};
  io::RunLog log;
  try {
    log = io::read_run_log(log_path, {"t"});  // the span only: not every record of a long log
  } catch (const io::RunLogError&) {
    return paper;
  }
  const auto& t = log.scalar("t");
  if (t.empty() || t.back() >= paper.back()) return paper;
  const double end = t.back();
  return {t.front(), end / 3.0, 2.0 * end / 3.0, end};
}

void run_render_command(const RenderCommandOptions& o, std::ostream& out, std::ostream& err) {
  mujoco::RunRenderRequest rq;
  rq.log_path = o.log_path;
  rq.out_dir = o.out_dir;
  rq.times = o.times.empty() ? figure7_default_times(o.log_path) : o.times;
  rq.testbed = o.scene == "both" || o.scene == "testbed";
  rq.satellite = o.scene == "both" || o.scene == "satellite";
  if (!rq.testbed && !rq.satellite) {
    throw UsageError("--scene: '" + o.scene + "' is not one of both, testbed, satellite");
  }
  rq.frame.width = o.width;
  rq.frame.height = o.height;
  rq.video_path = o.video_path;
  rq.fps = o.fps;

  mujoco::RunRenderProgress progress;
  progress.log_warning = [&err](const std::string& w) {
    err << "spacehil: warning: " << w << '\n';
  };
  progress.figure_written = [&](const mujoco::RunRenderResult& r) {
    const std::size_t times = rq.times.size(), scenes = r.scenes.size();
    out << "figure 7: " << times << " time" << (times == 1 ? "" : "s") << " x " << scenes
        << " scene" << (scenes == 1 ? "" : "s") << ", " << o.width << "x" << o.height << ", from '"
        << o.log_path << "' (" << mujoco::seconds_text(r.log_start, 3) << " .. "
        << mujoco::seconds_text(r.log_end, 3) << " s)\n";
    for (const std::string& f : r.figure_files) out << "  " << f << '\n';
  };
  if (!o.quiet && ::isatty(STDERR_FILENO)) {
    progress.video_frame = [&err](std::size_t done, std::size_t frames) {
      const double f = static_cast<double>(done) / static_cast<double>(frames);
      const int width = 40, filled = static_cast<int>(f * width);
      err << "\rvideo [" << std::string(static_cast<std::size_t>(filled), '#')
          << std::string(static_cast<std::size_t>(width - filled), ' ') << "] " << done << "/"
          << frames << " frames" << std::flush;
      if (done == frames) err << '\n';
    };
  }

  mujoco::RunRenderResult r;
  try {
    r = mujoco::render_run(rq, progress);
  } catch (const mujoco::RunRenderInputError& e) {
    throw UsageError(e.what());
  }
  if (r.video_frames > 0) {
    const double wall = r.video_wall_s;
    out << "video: " << r.video_frames << " frames at " << o.fps << " fps, " << r.video_width << "x"
        << r.video_height << " -> " << o.video_path << " (" << std::fixed << std::setprecision(1)
        << wall << " s, " << std::setprecision(0)
        << 1e3 * wall / static_cast<double>(r.video_frames) << " ms per frame)\n";
  }
}

CLI::App* add_render_command(CLI::App& app, RenderCommandOptions& o, std::ostream& out,
                             std::ostream& err) {
  auto* cmd = app.add_subcommand(
      "render",
      "render camera frames of a run offscreen with MuJoCo (the paper's figure 7): the virtual "
      "test-bed at the measured joint angles and the model's free-floating satellite, as PNG, "
      "and optionally a video of the whole run (ffmpeg)");
  cmd->add_option("log", o.log_path, "run log file (.h5)")->required()->type_name("RUN.h5");
  cmd->add_option("--out", o.out_dir, "output directory (created if needed)")
      ->required()
      ->type_name("DIR");
  cmd->add_option("--times", o.times,
                  "frame times [s], comma-separated (default: the paper's 0,6.6,13.3,20; a log "
                  "shorter than 20 s: its start, thirds and end)")
      ->delimiter(',')
      ->type_name("T,...");
  cmd->add_option("--width", o.width, "frame width [px]")
      ->check(CLI::Range(16, 4096))
      ->capture_default_str();
  cmd->add_option("--height", o.height, "frame height [px]")
      ->check(CLI::Range(16, 4096))
      ->capture_default_str();
  cmd->add_option("--scene", o.scene, "what to draw")
      ->check(CLI::IsMember({"both", "testbed", "satellite"}))
      ->capture_default_str();
  cmd->add_option("--video", o.video_path, "also write a video of the whole run (H.264 via ffmpeg)")
      ->type_name("FILE.mp4");
  cmd->add_option("--fps", o.fps, "video frame rate")
      ->check(CLI::Range(0.1, 240.0))
      ->capture_default_str();
  cmd->add_flag("--quiet", o.quiet, "no progress bar");
  cmd->footer(
      "Writes DIR/fig07_<scene>_t<time>.png per scene and time and DIR/fig07.png (all frames: "
      "one row per scene). Exit codes: 0 ok, 2 bad input (the message names the file or the "
      "time and the log's range), 1 unexpected failure.");
  cmd->callback([&o, &out, &err] {
    if (o.log_path.empty()) throw UsageError("render: empty run log file name");
    if (o.out_dir.empty()) throw UsageError("--out: empty directory name");
    run_render_command(o, out, err);
  });
  return cmd;
}

}  // namespace spacehil::app
