#include "render_command.hpp"

#include <spawn.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <chrono>
#include <cmath>
#include <csignal>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <iomanip>
#include <memory>
#include <optional>
#include <sstream>
#include <system_error>

#include "model_command.hpp"  // UsageError
#include "spacehil/mujoco/render.hpp"
#include "spacehil/io/run_log_reader.hpp"
#include "spacehil/io/scenario_yaml.hpp"

extern char** environ;

namespace spacehil::app {
namespace {

namespace fs = std::filesystem;

// The logged trajectory, sampled at any time inside the log by linear interpolation.
class Track {
 public:
  Track(const io::RunLog& log, bool need_satellite) : n_(log.n_joints) {
    t_ = &log.scalar("t");  // RunLogError (names file and dataset) if absent
    theta_ = &log.array("theta_measured");
    if (need_satellite) {
      r_ = &log.array("r_s_ine");
      q_ = &log.array("q_ine_sat");
      if (r_->cols() != 3 || q_->cols() != 4) {
        throw UsageError("'" + log.path + "': r_s_ine / q_ine_sat have " +
                         std::to_string(r_->cols()) + " / " + std::to_string(q_->cols()) +
                         " columns, expected 3 / 4");
      }
    }
    const std::size_t rows =
        std::min<std::size_t>(t_->size(), static_cast<std::size_t>(theta_->rows()));
    records_ = rows;
    if (records_ == 0) throw UsageError("'" + log.path + "' holds no records: nothing to render");
    if (theta_->cols() != n_) {
      throw UsageError("'" + log.path + "': theta_measured has " + std::to_string(theta_->cols()) +
                       " columns, the log's arm " + std::to_string(n_) + " joints");
    }
    for (std::size_t i = 1; i < records_; ++i) {
      if (!((*t_)[i] >= (*t_)[i - 1])) {
        throw UsageError("'" + log.path + "': time t is not increasing at record " +
                         std::to_string(i));
      }
    }
  }

  double start() const { return t_->front(); }
  double end() const { return (*t_)[records_ - 1]; }
  bool contains(double t) const { return t >= start() - kTimeSlack && t <= end() + kTimeSlack; }

  VectorJ theta(double t) const {
    const auto [i, a] = locate(t);
    VectorJ th(n_);
    for (int j = 0; j < n_; ++j) th[j] = (1 - a) * (*theta_)(i, j) + a * (*theta_)(next(i), j);
    return th;
  }

  SatellitePose pose(double t) const {
    const auto [i, a] = locate(t);
    SatellitePose p;
    p.r_s_ine = (1 - a) * r_->row(i).transpose() + a * r_->row(next(i)).transpose();
    Eigen::Vector4d q0 = q_->row(i).transpose(), q1 = q_->row(next(i)).transpose();
    if (q0.dot(q1) < 0) q1 = -q1;  // the same rotation: take the short way
    Eigen::Vector4d q = (1 - a) * q0 + a * q1;
    if (!(q.norm() > 0.0))
      throw UsageError("satellite quaternion is zero at t = " + std::to_string(t));
    q.normalize();
    p.R_ine_sat = Eigen::Quaterniond(q[0], q[1], q[2], q[3]).toRotationMatrix();
    return p;
  }

  // Every k-th record (at most ~max_samples of them, and the last).
  std::vector<double> sample_times(std::size_t max_samples) const {
    const std::size_t step = std::max<std::size_t>(1, records_ / max_samples);
    std::vector<double> ts;
    for (std::size_t i = 0; i < records_; i += step) ts.push_back((*t_)[i]);
    ts.push_back(end());
    return ts;
  }

 private:
  // Times requested as 20 for a log ending at 19.9999999 (floating-point sums of the period)
  // are inside; nothing visibly different is drawn within this slack.
  static constexpr double kTimeSlack = 1e-6;

  std::size_t next(std::size_t i) const { return std::min(i + 1, records_ - 1); }

  std::pair<std::size_t, double> locate(double t) const {
    const auto begin = t_->begin(), last = t_->begin() + static_cast<std::ptrdiff_t>(records_);
    if (t <= start()) return {0, 0.0};
    if (t >= end()) return {records_ - 1, 0.0};
    const auto it = std::upper_bound(begin, last, t);  // first record after t (exists)
    const std::size_t i = static_cast<std::size_t>(it - begin) - 1;
    const double dt = (*t_)[i + 1] - (*t_)[i];
    return {i, dt > 0 ? (t - (*t_)[i]) / dt : 0.0};
  }

  int n_;
  std::size_t records_ = 0;
  const std::vector<double>* t_ = nullptr;
  const Eigen::MatrixXd* theta_ = nullptr;
  const Eigen::MatrixXd* r_ = nullptr;
  const Eigen::MatrixXd* q_ = nullptr;
};

std::string seconds_text(double t, int decimals) {
  std::ostringstream os;
  os << std::fixed << std::setprecision(decimals) << t;
  return os.str();
}

// "06.6" (one decimal) or "06.625" (three): zero-padded so names sort by time.
std::string time_tag(double t, int decimals) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%0*.*f", decimals + 3, decimals, t);
  return buf;
}

bool multiple_of_tenth(double t) { return std::abs(t * 10.0 - std::round(t * 10.0)) < 1e-6; }

// ffmpeg's absolute path: $SPACEHIL_FFMPEG if set (tests, a non-Debian build), else the first
// executable `ffmpeg` on PATH. Throws UsageError when there is none.
std::string find_ffmpeg() {
  if (const char* e = std::getenv("SPACEHIL_FFMPEG"); e != nullptr && *e != '\0') {
    if (::access(e, X_OK) != 0) {
      throw UsageError(std::string("--video: SPACEHIL_FFMPEG='") + e +
                       "' is not an executable file");
    }
    return e;
  }
  const char* path = std::getenv("PATH");
  std::stringstream ss(path != nullptr ? path : "");
  std::string dir;
  while (std::getline(ss, dir, ':')) {
    // An empty PATH entry means the current directory.
    const std::string candidate = (dir.empty() ? std::string(".") : dir) + "/ffmpeg";
    struct stat st {};
    if (::stat(candidate.c_str(), &st) == 0 && S_ISREG(st.st_mode) &&
        ::access(candidate.c_str(), X_OK) == 0) {
      return candidate;
    }
  }
  throw UsageError(
      "--video: ffmpeg not found on PATH; install it (Debian: apt-get install ffmpeg, or "
      "scripts/install-deps) or leave out --video");
}

// Raw RGB frames into ffmpeg's stdin; ffmpeg encodes them to H.264 (yuv420p, which needs even
// sizes: the pad filter adds a pixel where needed). Started without a shell, so any file name
// is passed as is. SIGPIPE is ignored while it runs, so an ffmpeg that dies shows as a write
// error and its exit status instead of killing us.
class FfmpegPipe {
 public:
  FfmpegPipe(const std::string& ffmpeg, const std::string& file, int width, int height, double fps)
      : file_(file), width_(width), height_(height) {
    int fds[2];
    if (::pipe(fds) != 0) throw std::runtime_error(std::string("pipe: ") + std::strerror(errno));
    const std::string size = std::to_string(width) + "x" + std::to_string(height);
    std::ostringstream rate;
    rate << std::setprecision(17) << fps;
    std::vector<std::string> args{ffmpeg,
                                  "-hide_banner",
                                  "-loglevel",
                                  "error",
                                  "-y",
                                  "-f",
                                  "rawvideo",
                                  "-pix_fmt",
                                  "rgb24",
                                  "-s",
                                  size,
                                  "-framerate",
                                  rate.str(),
                                  "-i",
                                  "pipe:0",
                                  "-vf",
                                  "pad=ceil(iw/2)*2:ceil(ih/2)*2",
                                  "-c:v",
                                  "libx264",
                                  "-preset",
                                  "veryfast",
                                  "-crf",
                                  "20",
                                  "-pix_fmt",
                                  "yuv420p",
                                  "-movflags",
                                  "+faststart",
                                  file};
    std::vector<char*> argv;
    for (std::string& a : args) argv.push_back(a.data());
    argv.push_back(nullptr);
    posix_spawn_file_actions_t actions;
    posix_spawn_file_actions_init(&actions);
    posix_spawn_file_actions_adddup2(&actions, fds[0], STDIN_FILENO);
    posix_spawn_file_actions_addclose(&actions, fds[0]);
    posix_spawn_file_actions_addclose(&actions, fds[1]);
    const int rc = ::posix_spawn(&pid_, ffmpeg.c_str(), &actions, nullptr, argv.data(), environ);
    posix_spawn_file_actions_destroy(&actions);
    ::close(fds[0]);
    if (rc != 0) {
      ::close(fds[1]);
      throw std::runtime_error("cannot start '" + ffmpeg + "': " + std::strerror(rc));
    }
    fd_ = fds[1];
    previous_sigpipe_ = std::signal(SIGPIPE, SIG_IGN);
  }

  ~FfmpegPipe() {
    if (pid_ > 0) {
      if (fd_ >= 0) ::close(fd_);
      int status = 0;
      ::waitpid(pid_, &status, 0);
    }
    if (previous_sigpipe_ != SIG_ERR) std::signal(SIGPIPE, previous_sigpipe_);
  }
  FfmpegPipe(const FfmpegPipe&) = delete;
  FfmpegPipe& operator=(const FfmpegPipe&) = delete;

  void write(const mujoco::Image& frame) {
    if (frame.width != width_ || frame.height != height_) {
      throw std::logic_error("video frame size changed");
    }
    const std::uint8_t* p = frame.rgb.data();
    std::size_t left = frame.rgb.size();
    while (left > 0) {
      const ssize_t got = ::write(fd_, p, left);
      if (got < 0 && errno == EINTR) continue;
      if (got <= 0) {
        const std::string why = std::strerror(errno);
        finish();  // reaps ffmpeg; throws with its status if it failed
        throw std::runtime_error("--video: writing frames to ffmpeg failed: " + why);
      }
      p += got;
      left -= static_cast<std::size_t>(got);
    }
  }

  // Closes the pipe and waits for ffmpeg; throws if it did not exit with 0.
  void finish() {
    if (pid_ <= 0) return;
    ::close(fd_);
    fd_ = -1;
    int status = 0;
    while (::waitpid(pid_, &status, 0) < 0 && errno == EINTR) {
    }
    pid_ = -1;
    if (!WIFEXITED(status) || WEXITSTATUS(status) != 0) {
      throw std::runtime_error("--video: ffmpeg failed writing '" + file_ + "' (" +
                               (WIFEXITED(status)
                                    ? "exit status " + std::to_string(WEXITSTATUS(status))
                                    : std::string("killed by a signal")) +
                               "; its message is above)");
    }
  }

 private:
  std::string file_;
  int width_, height_;
  pid_t pid_ = -1;
  int fd_ = -1;
  void (*previous_sigpipe_)(int) = SIG_ERR;
};

void make_directory(const std::string& dir, const std::string& what) {
  std::error_code ec;
  fs::create_directories(dir, ec);
  if (ec || !fs::is_directory(dir)) {
    throw UsageError(what + ": cannot create directory '" + dir + "'" +
                     (ec ? ": " + ec.message() : ": a file of that name exists"));
  }
}

struct SceneSet {
  std::unique_ptr<mujoco::SceneRenderer> testbed, satellite;
  const Track* track = nullptr;

  // The frames of every scene at time t, in row order (test-bed first).
  std::vector<mujoco::Image> render(double t, const std::string& label) {
    std::vector<mujoco::Image> frames;
    const VectorJ theta = track->theta(t);
    if (testbed) {
      testbed->set_configuration(theta);
      frames.push_back(testbed->render(label, "virtual test-bed: measured joints"));
    }
    if (satellite) {
      satellite->set_configuration(track->pose(t), theta);
      frames.push_back(satellite->render(label, "model: free-floating satellite (ghost: t = 0)"));
    }
    return frames;
  }
};

// Fixes the scene's camera for the whole run: the viewpoint from the arm's mean reach direction
// (default_view) and the framing from the robot's bounds over the sampled configurations.
template <class SetConfiguration>
void frame_scene(mujoco::SceneRenderer& r, const std::vector<double>& times, double aspect,
                 SetConfiguration set_configuration) {
  std::vector<Vector3d> pts;
  Vector3d reach = Vector3d::Zero();
  for (double t : times) {
    set_configuration(t);
    r.append_bounds(pts);
    Vector3d d = r.end_effector() - r.arm_base();
    d.z() = 0.0;
    if (d.norm() > 1e-6) reach += d.normalized();
  }
  if (r.kind() == mujoco::SceneKind::Testbed) pts.push_back(r.arm_base());  // the pedestal's foot
  r.set_camera(
      mujoco::fit_camera(pts, mujoco::default_view(r.kind(), reach), r.options().fovy_deg, aspect));
}

}  // namespace

void run_render_command(const RenderCommandOptions& o, std::ostream& out, std::ostream& err) {
  const bool want_testbed = o.scene == "both" || o.scene == "testbed";
  const bool want_satellite = o.scene == "both" || o.scene == "satellite";
  if (!want_testbed && !want_satellite) {
    throw UsageError("--scene: '" + o.scene + "' is not one of both, testbed, satellite");
  }
  if (o.times.empty()) throw UsageError("--times: no time given");
  for (double t : o.times) {
    if (!std::isfinite(t)) throw UsageError("--times: not a finite number");
  }
  // Name tags of the frames, checked before anything is rendered.
  const int decimals = std::all_of(o.times.begin(), o.times.end(), multiple_of_tenth) ? 1 : 3;
  std::vector<std::string> tags;
  for (double t : o.times) {
    const std::string tag = time_tag(t, decimals);
    if (std::find(tags.begin(), tags.end(), tag) != tags.end()) {
      throw UsageError("--times: " + seconds_text(t, decimals) +
                       " s is given twice (or two times round to the same file name)");
    }
    tags.push_back(tag);
  }

  io::RunLog log;
  try {
    log = io::read_run_log(o.log_path);
  } catch (const io::RunLogError& e) {
    throw UsageError(e.what());  // names the file (and the dataset)
  }
  for (const std::string& w : log.warnings) err << "spacehil: warning: " << w << '\n';
  std::optional<Track> track;
  try {
    track.emplace(log, want_satellite);
  } catch (const io::RunLogError& e) {
    throw UsageError(e.what());
  }
  for (double t : o.times) {
    if (!track->contains(t)) {
      throw UsageError("--times: t = " + seconds_text(t, 3) + " s is outside the log '" +
                       o.log_path + "', which runs from " + seconds_text(track->start(), 3) +
                       " to " + seconds_text(track->end(), 3) + " s");
    }
  }
  Scenario sc;
  try {
    sc = io::load_scenario_string(log.scenario_yaml, o.log_path + " (scenario attribute)");
  } catch (const io::ScenarioError& e) {
    throw UsageError(std::string("the log's scenario cannot be loaded: ") + e.what());
  }
  if (sc.system.arm.n != log.n_joints) {
    throw UsageError("'" + o.log_path + "' logs " + std::to_string(log.n_joints) +
                     " joints, its scenario's robot '" + sc.robot + "' has " +
                     std::to_string(sc.system.arm.n));
  }

  std::string ffmpeg;
  if (!o.video_path.empty()) {
    ffmpeg = find_ffmpeg();
    if (!(o.fps > 0.0 && o.fps <= 240.0)) throw UsageError("--fps must be in (0, 240]");
    if (fs::is_directory(o.video_path)) {
      throw UsageError("--video: '" + o.video_path + "' is a directory, not a file name");
    }
    const fs::path parent = fs::path(o.video_path).parent_path();
    if (!parent.empty()) make_directory(parent.string(), "--video");
  }
  make_directory(o.out_dir, "--out");

  mujoco::RenderOptions ro;
  ro.width = o.width;
  ro.height = o.height;
  SceneSet scenes;
  scenes.track = &*track;
  // The camera is fixed for the run and frames the robot over the whole log (every record would
  // be overkill: ~400 samples catch the swept volume), so the frames compare like photographs.
  const std::vector<double> framing_times = track->sample_times(400);
  const double aspect = static_cast<double>(o.width) / o.height;
  if (want_testbed) {
    FixedBaseModel fb;
    fb.arm = sc.system.arm;
    fb.R_ine_base = sc.testbed.R_world_base;
    fb.r_base_ine.setZero();
    fb.gravity_ine = sc.testbed.gravity_world;
    scenes.testbed = std::make_unique<mujoco::SceneRenderer>(fb, ro);
    frame_scene(*scenes.testbed, framing_times, aspect,
                [&](double t) { scenes.testbed->set_configuration(track->theta(t)); });
  }
  if (want_satellite) {
    scenes.satellite = std::make_unique<mujoco::SceneRenderer>(sc.system, ro);
    frame_scene(*scenes.satellite, framing_times, aspect, [&](double t) {
      scenes.satellite->set_configuration(track->pose(t), track->theta(t));
    });
    scenes.satellite->set_ghost(track->pose(track->start()));
  }
  const std::vector<std::string> scene_names = [&] {
    std::vector<std::string> v;
    if (want_testbed) v.emplace_back("testbed");
    if (want_satellite) v.emplace_back("satellite");
    return v;
  }();

  // ---- Figure 7: one PNG per scene and time, and the composite ----
  std::vector<std::string> written;
  std::vector<std::vector<mujoco::Image>> columns;
  for (std::size_t k = 0; k < o.times.size(); ++k) {
    const double t = o.times[k];
    const std::string& tag = tags[k];
    const std::string label = "t = " + seconds_text(t, decimals) + " s";
    std::vector<mujoco::Image> frames =
        scenes.render(std::clamp(t, track->start(), track->end()), label);
    for (std::size_t s = 0; s < frames.size(); ++s) {
      const std::string file =
          (fs::path(o.out_dir) / ("fig07_" + scene_names[s] + "_t" + tag + ".png")).string();
      mujoco::write_png(file, frames[s]);
      written.push_back(file);
    }
    columns.push_back(std::move(frames));
  }
  {
    const int gap = 6;
    const int cols = static_cast<int>(columns.size()), rows = static_cast<int>(scene_names.size());
    mujoco::Image sheet(cols * o.width + (cols + 1) * gap, rows * o.height + (rows + 1) * gap, 255);
    for (int c = 0; c < cols; ++c) {
      for (int r = 0; r < rows; ++r) {
        mujoco::blit(columns[c][r], sheet, gap + c * (o.width + gap), gap + r * (o.height + gap));
      }
    }
    const std::string file = (fs::path(o.out_dir) / "fig07.png").string();
    mujoco::write_png(file, sheet);
    written.push_back(file);
  }
  out << "figure 7: " << o.times.size() << " time" << (o.times.size() == 1 ? "" : "s") << " x "
      << scene_names.size() << " scene" << (scene_names.size() == 1 ? "" : "s") << ", " << o.width
      << "x" << o.height << ", from '" << o.log_path << "' (" << seconds_text(track->start(), 3)
      << " .. " << seconds_text(track->end(), 3) << " s)\n";
  for (const std::string& f : written) out << "  " << f << '\n';

  // ---- Video of the whole log ----
  if (!o.video_path.empty()) {
    const double span = track->end() - track->start();
    const std::size_t frames = static_cast<std::size_t>(std::floor(span * o.fps + 1e-9)) + 1;
    const int W = o.width * static_cast<int>(scene_names.size());
    FfmpegPipe pipe(ffmpeg, o.video_path, W, o.height, o.fps);
    const bool tty = !o.quiet && ::isatty(STDERR_FILENO);
    mujoco::Image frame(W, o.height);
    const auto started = std::chrono::steady_clock::now();
    for (std::size_t k = 0; k < frames; ++k) {
      const double t = std::min(track->start() + static_cast<double>(k) / o.fps, track->end());
      const std::vector<mujoco::Image> parts = scenes.render(t, "t = " + seconds_text(t, 2) + " s");
      for (std::size_t s = 0; s < parts.size(); ++s) {
        mujoco::blit(parts[s], frame, static_cast<int>(s) * o.width, 0);
      }
      pipe.write(frame);
      if (tty) {
        const double f = static_cast<double>(k + 1) / static_cast<double>(frames);
        const int width = 40, filled = static_cast<int>(f * width);
        err << "\rvideo [" << std::string(static_cast<std::size_t>(filled), '#')
            << std::string(static_cast<std::size_t>(width - filled), ' ') << "] " << (k + 1) << "/"
            << frames << " frames" << std::flush;
      }
    }
    if (tty) err << '\n';
    pipe.finish();
    const double wall =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - started).count();
    out << "video: " << frames << " frames at " << o.fps << " fps, " << W << "x" << o.height
        << " -> " << o.video_path << " (" << std::fixed << std::setprecision(1) << wall << " s, "
        << std::setprecision(0) << 1e3 * wall / static_cast<double>(frames) << " ms per frame)\n";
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
  cmd->add_option("--times", o.times, "frame times [s], comma-separated (default: the paper's)")
      ->delimiter(',')
      ->type_name("T,...")
      ->capture_default_str();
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
