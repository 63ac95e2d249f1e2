#include "spacehil/mujoco/render_run.hpp"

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
#include <tuple>

#include "spacehil/io/run_log_reader.hpp"
#include "spacehil/io/scenario_yaml.hpp"
#include "spacehil/model/error.hpp"
#include "spacehil/runtime/capture.hpp"
#include "spacehil/runtime/emulation_mockup.hpp"

extern char** environ;

namespace spacehil::mujoco {
namespace {

namespace fs = std::filesystem;

// The logged trajectory, sampled at any time inside the log by linear interpolation.
class Track {
 public:
  Track(const io::RunLog& log, bool need_satellite) : n_(log.n_joints) {
    t_ = &log.scalar("t");  // RunLogError (names file and dataset) if absent
    theta_ = &log.array("theta_measured");
    // A capture's target (logs from before have no such columns; runs without one log zeros).
    if (log.has("capture_phase") && log.has("r_target_ine") && log.has("q_ine_target")) {
      const std::vector<double>& phase = log.scalar("capture_phase");
      target_ = std::any_of(phase.begin(), phase.end(), [](double p) { return p != 0.0; });
      // An emulation's moving mock-up keeps its box in the same columns (logs from 2026-12-22).
      logged_mockup_ = !target_ && log.has("theta_emulated") &&
                       log.array("q_ine_target").cwiseAbs().maxCoeff() > 0.0;
      if (target_ || logged_mockup_) {
        rt_ = &log.array("r_target_ine");
        qt_ = &log.array("q_ine_target");
      }
    }
    if (need_satellite || target_) {
      r_ = &log.array("r_s_ine");
      q_ = &log.array("q_ine_sat");
      if (r_->cols() != 3 || q_->cols() != 4) {
        throw RunRenderInputError("'" + log.path + "': r_s_ine / q_ine_sat have " +
                                  std::to_string(r_->cols()) + " / " + std::to_string(q_->cols()) +
                                  " columns, expected 3 / 4");
      }
    }
    const std::size_t rows =
        std::min<std::size_t>(t_->size(), static_cast<std::size_t>(theta_->rows()));
    records_ = rows;
    if (records_ == 0) {
      throw RunRenderInputError("'" + log.path + "' holds no records: nothing to render");
    }
    if (theta_->cols() != n_) {
      throw RunRenderInputError("'" + log.path + "': theta_measured has " +
                                std::to_string(theta_->cols()) + " columns, the log's arm " +
                                std::to_string(n_) + " joints");
    }
    for (std::size_t i = 1; i < records_; ++i) {
      if (!((*t_)[i] >= (*t_)[i - 1])) {
        throw RunRenderInputError("'" + log.path + "': time t is not increasing at record " +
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
    if (!(q.norm() > 0.0)) {
      throw RunRenderInputError("satellite quaternion is zero at t = " + std::to_string(t));
    }
    q.normalize();
    p.R_ine_sat = Eigen::Quaterniond(q[0], q[1], q[2], q[3]).toRotationMatrix();
    return p;
  }

  bool has_target() const { return target_; }
  bool has_logged_mockup() const { return logged_mockup_; }
  // The target's CoM pose in the inertial frame.
  std::pair<Vector3d, Matrix3d> target(double t) const {
    const auto [i, a] = locate(t);
    const Vector3d r = (1 - a) * rt_->row(i).transpose() + a * rt_->row(next(i)).transpose();
    Eigen::Vector4d q0 = qt_->row(i).transpose(), q1 = qt_->row(next(i)).transpose();
    if (q0.dot(q1) < 0) q1 = -q1;
    Eigen::Vector4d q = (1 - a) * q0 + a * q1;
    if (!(q.norm() > 0.0)) q = Eigen::Vector4d(1, 0, 0, 0);
    q.normalize();
    return {r, Eigen::Quaterniond(q[0], q[1], q[2], q[3]).toRotationMatrix()};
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

  bool target_ = false;
  bool logged_mockup_ = false;
  const Eigen::MatrixXd* rt_ = nullptr;
  const Eigen::MatrixXd* qt_ = nullptr;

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

std::string time_label(double t, int decimals) { return "t = " + seconds_text(t, decimals) + " s"; }

// "06.6" (one decimal) or "06.625" (three): zero-padded so names sort by time.
std::string time_tag(double t, int decimals) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%0*.*f", decimals + 3, decimals, t);
  return buf;
}

bool multiple_of_tenth(double t) { return std::abs(t * 10.0 - std::round(t * 10.0)) < 1e-6; }

// ffmpeg's absolute path: $SPACEHIL_FFMPEG if set (tests, a non-Debian build), else the first
// executable `ffmpeg` on PATH. Throws RunRenderInputError when there is none.
std::string find_ffmpeg() {
  if (const char* e = std::getenv("SPACEHIL_FFMPEG"); e != nullptr && *e != '\0') {
    if (::access(e, X_OK) != 0) {
      throw RunRenderInputError(std::string("--video: SPACEHIL_FFMPEG='") + e +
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
  throw RunRenderInputError(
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
    if (::pipe(fds) != 0) throw RenderError(std::string("pipe: ") + std::strerror(errno));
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
      throw RenderError("cannot start '" + ffmpeg + "': " + std::strerror(rc));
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

  void write(const Image& frame) {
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
        throw RenderError("--video: writing frames to ffmpeg failed: " + why);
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
      throw RenderError("--video: ffmpeg failed writing '" + file_ + "' (" +
                        (WIFEXITED(status) ? "exit status " + std::to_string(WEXITSTATUS(status))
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
    throw RunRenderInputError(what + ": cannot create directory '" + dir + "'" +
                              (ec ? ": " + ec.message() : ": a file of that name exists"));
  }
}

// A row of the figure, a column of the video.
struct Scene {
  std::string name;     // in the file names
  std::string caption;  // at the bottom of every frame
  std::unique_ptr<SceneRenderer> renderer;
};

// Puts the scene's robot in the logged configuration at time t.
void set_configuration(SceneRenderer& r, const Track& track, double t) {
  if (r.kind() == SceneKind::Testbed) {
    r.set_configuration(track.theta(t));
  } else {
    r.set_configuration(track.pose(t), track.theta(t));
  }
}

// Where the target box goes in a scene's world: the inertial frame itself in the satellite
// scene; in the test-bed's, the target's pose relative to the arm base (as the model says),
// with the base at the test-bed's origin and mounting.
// An emulation's contact mock-up (docs/emulation.md): fixed to the arm base, or the free body
// of a moving one, which the scenario alone determines (its motion needs no log columns). The
// test-bed saw a moving one `delay` late (the command delay, as the emulated joints it was sent).
struct MockupView {
  bool on = false;
  ContactMockup mockup;
  FreeBody body0;
  double delay = 0.0;  // s
};

struct TargetView {
  bool on = false;
  Vector3d half_extents = Vector3d::Zero();
  Satellite satellite;  // its mounting of the arm base
  Matrix3d R_world_base = Matrix3d::Identity();
  MockupView mockup;
};

// The mock-up's pose in the scene's world at time t (false: none to draw).
bool mockup_in_scene(const SceneRenderer& r, const Track& track, double t, const TargetView& tv,
                     Vector3d& c, Matrix3d& R) {
  const MockupView& mv = tv.mockup;
  if (!mv.on) return false;
  const bool testbed = r.kind() == SceneKind::Testbed;
  Matrix3d R_base_box = mv.mockup.R_base_box;
  Vector3d c_base = mv.mockup.center_base;
  if (mv.mockup.moving) {
    const double tb = testbed ? std::max(track.start(), t - mv.delay) : t;
    MockupMotion m;
    if (track.has_logged_mockup()) {  // the emulation's own box: a reactive one went where pushed
      std::tie(m.r, m.R) = track.target(tb);
    } else {  // older logs: the kinematic body from its start
      FreeBody body = mv.body0;
      body.advance(tb - track.start());
      m = mockup_in_inertial(body);
    }
    if (!testbed) {
      c = m.r;
      R = m.R;
      return true;
    }
    target_in_base(tv.satellite, track.pose(tb), m.r, m.R, R_base_box, c_base);
  } else if (!testbed) {
    const SatellitePose p = track.pose(t);
    const Matrix3d R_ine_base = p.R_ine_sat * tv.satellite.R_sat_base;
    c = p.r_s_ine + p.R_ine_sat * tv.satellite.r_q_sat + R_ine_base * c_base;
    R = R_ine_base * R_base_box;
    return true;
  }
  c = tv.R_world_base * c_base;
  R = tv.R_world_base * R_base_box;
  return true;
}

// The target's pose in the scene's world at time t (false: none to draw).
bool target_in_scene(const SceneRenderer& r, const Track& track, double t, const TargetView& tv,
                     Vector3d& r_t, Matrix3d& R_t) {
  if (!tv.on || !track.has_target()) return false;
  std::tie(r_t, R_t) = track.target(t);
  if (r.kind() == SceneKind::Testbed) {
    Matrix3d R_base_t;
    Vector3d r_t_base;
    target_in_base(tv.satellite, track.pose(t), r_t, R_t, R_base_t, r_t_base);
    r_t = tv.R_world_base * r_t_base;
    R_t = tv.R_world_base * R_base_t;
  }
  return true;
}

void place_target(SceneRenderer& r, const Track& track, double t, const TargetView& tv) {
  Vector3d r_t;
  Matrix3d R_t;
  if (target_in_scene(r, track, t, tv, r_t, R_t)) r.set_box(r_t, R_t, tv.half_extents);
  if (mockup_in_scene(r, track, t, tv, r_t, R_t)) r.set_box(r_t, R_t, tv.mockup.mockup.half_extents, BoxKind::Mockup);
}

// The frames of every scene at time t, in row order (test-bed first).
std::vector<Image> render_scenes(std::vector<Scene>& scenes, const Track& track, double t,
                                 const std::string& label, const TargetView& tv) {
  std::vector<Image> frames;
  for (Scene& s : scenes) {
    set_configuration(*s.renderer, track, t);
    place_target(*s.renderer, track, t, tv);
    frames.push_back(s.renderer->render(label, s.caption));
  }
  return frames;
}

// Fixes the scene's camera for the whole run: the viewpoint from the arm's mean reach direction
// (default_view) and the framing from the robot's bounds over the sampled configurations.
void frame_scene(SceneRenderer& r, const Track& track, const std::vector<double>& times,
                 double aspect, const TargetView& tv) {
  std::vector<Vector3d> pts;
  Vector3d reach = Vector3d::Zero();
  for (double t : times) {
    set_configuration(r, track, t);
    r.append_bounds(pts);
    Vector3d r_t;
    Matrix3d R_t;
    if (target_in_scene(r, track, t, tv, r_t, R_t)) {  // its bounding sphere, as a box's corners
      const double h = tv.half_extents.norm();
      for (int c = 0; c < 8; ++c)
        pts.push_back(r_t + h * Vector3d(c & 1 ? 1 : -1, c & 2 ? 1 : -1, c & 4 ? 1 : -1));
    }
    // (Not the mock-up: a contact partner sits at the arm's reach, and the camera keeps the
    // framing of the same run without it.)
    Vector3d d = r.end_effector() - r.arm_base();
    d.z() = 0.0;
    if (d.norm() > 1e-6) reach += d.normalized();
  }
  if (r.kind() == SceneKind::Testbed) pts.push_back(r.arm_base());  // the pedestal's foot
  r.set_camera(fit_camera(pts, default_view(r.kind(), reach), r.options().fovy_deg, aspect));
}

// A mesh the robot's file names but that cannot be found or read is bad input (exit 2).
template <class Model>
std::unique_ptr<SceneRenderer> make_renderer(const Model& model, const RenderOptions& o,
                                             const std::string& log_path) {
  try {
    return std::make_unique<SceneRenderer>(model, o);
  } catch (const ModelError& e) {
    throw RunRenderInputError("'" + log_path + "': the robot cannot be drawn: " + e.what());
  }
}

}  // namespace

std::string seconds_text(double seconds, int decimals) {
  std::ostringstream os;
  os << std::fixed << std::setprecision(decimals) << seconds;
  return os.str();
}

RunRenderResult render_run(const RunRenderRequest& rq, const RunRenderProgress& progress) {
  if (!rq.testbed && !rq.satellite) throw RunRenderInputError("render: no scene to draw");
  if (rq.times.empty()) throw RunRenderInputError("--times: no time given");
  for (double t : rq.times) {
    if (!std::isfinite(t)) throw RunRenderInputError("--times: not a finite number");
  }
  // Name tags of the frames, checked before anything is rendered.
  const int decimals = std::all_of(rq.times.begin(), rq.times.end(), multiple_of_tenth) ? 1 : 3;
  std::vector<std::string> tags;
  for (double t : rq.times) {
    const std::string tag = time_tag(t, decimals);
    if (std::find(tags.begin(), tags.end(), tag) != tags.end()) {
      throw RunRenderInputError("--times: " + seconds_text(t, decimals) +
                                " s is given twice (or two times round to the same file name)");
    }
    tags.push_back(tag);
  }

  io::RunLog log;
  std::optional<Track> track;
  try {
    log = io::read_run_log(rq.log_path);
    if (progress.log_warning) {
      for (const std::string& w : log.warnings) progress.log_warning(w);
    }
    track.emplace(log, rq.satellite);
  } catch (const io::RunLogError& e) {
    throw RunRenderInputError(e.what());  // names the file (and the dataset)
  }
  RunRenderResult result;
  result.log_start = track->start();
  result.log_end = track->end();
  for (double t : rq.times) {
    if (!track->contains(t)) {
      throw RunRenderInputError("--times: t = " + seconds_text(t, 3) + " s is outside the log '" +
                                rq.log_path + "', which runs from " +
                                seconds_text(result.log_start, 3) + " to " +
                                seconds_text(result.log_end, 3) + " s");
    }
  }
  Scenario sc;
  try {
    sc = io::load_scenario_string(log.scenario_yaml, rq.log_path + " (scenario attribute)");
  } catch (const io::ScenarioError& e) {
    throw RunRenderInputError(std::string("the log's scenario cannot be loaded: ") + e.what());
  }
  if (sc.system.arm.n != log.n_joints) {
    throw RunRenderInputError("'" + rq.log_path + "' logs " + std::to_string(log.n_joints) +
                              " joints, its scenario's robot '" + sc.robot + "' has " +
                              std::to_string(sc.system.arm.n));
  }

  std::string ffmpeg;
  if (!rq.video_path.empty()) {
    ffmpeg = find_ffmpeg();
    if (!(rq.fps > 0.0 && rq.fps <= 240.0)) throw RunRenderInputError("--fps must be in (0, 240]");
    if (fs::is_directory(rq.video_path)) {
      throw RunRenderInputError("--video: '" + rq.video_path + "' is a directory, not a file name");
    }
    const fs::path parent = fs::path(rq.video_path).parent_path();
    if (!parent.empty()) make_directory(parent.string(), "--video");
  }
  make_directory(rq.out_dir, "--out");

  const int width = rq.frame.width, height = rq.frame.height;
  TargetView target_view;
  target_view.on = sc.target_body.enabled;
  target_view.half_extents = sc.target_body.half_extents;
  target_view.satellite = sc.system.satellite;
  target_view.R_world_base = sc.testbed.R_world_base;
  if (sc.testbed.mockup.enabled && sc.emulation.enabled) {
    MockupView& mv = target_view.mockup;
    mv.on = true;
    mv.mockup = sc.testbed.mockup;
    mv.delay = sc.emulation.command_delay_cycles * sc.control_period;
    if (mv.mockup.moving) {
      mv.body0 = mockup_free_body(mv.mockup, sc.system.satellite, sc.satellite_initial);
      track.emplace(log, true);  // the test-bed scene needs the satellite's pose too
    }
  }
  std::vector<Scene> scenes;
  // The camera is fixed for the run and frames the robot over the whole log (every record would
  // be overkill: ~400 samples catch the swept volume), so the frames compare like photographs.
  const std::vector<double> framing_times = track->sample_times(400);
  const double aspect = static_cast<double>(width) / height;
  if (rq.testbed) {
    FixedBaseModel fb;
    fb.arm = sc.system.arm;
    fb.R_ine_base = sc.testbed.R_world_base;
    fb.r_base_ine.setZero();
    fb.gravity_ine = sc.testbed.gravity_world;
    scenes.push_back({"testbed", "virtual test-bed: measured joints",
                      make_renderer(fb, rq.frame, rq.log_path)});
    frame_scene(*scenes.back().renderer, *track, framing_times, aspect, target_view);
  }
  if (rq.satellite) {
    scenes.push_back({"satellite", "model: free-floating satellite (ghost: t = 0)",
                      make_renderer(sc.system, rq.frame, rq.log_path)});
    frame_scene(*scenes.back().renderer, *track, framing_times, aspect, target_view);
    scenes.back().renderer->set_ghost(track->pose(track->start()));
  }
  for (const Scene& s : scenes) result.scenes.push_back(s.name);

  // ---- Figure 7: one PNG per scene and time, and the composite ----
  std::vector<std::vector<Image>> columns;
  for (std::size_t k = 0; k < rq.times.size(); ++k) {
    const double t = rq.times[k];
    std::vector<Image> frames =
        render_scenes(scenes, *track, std::clamp(t, track->start(), track->end()),
                      time_label(t, decimals), target_view);
    for (std::size_t s = 0; s < frames.size(); ++s) {
      const std::string file =
          (fs::path(rq.out_dir) / ("fig07_" + scenes[s].name + "_t" + tags[k] + ".png")).string();
      write_png(file, frames[s]);
      result.figure_files.push_back(file);
    }
    columns.push_back(std::move(frames));
  }
  {
    const int gap = 6;
    const int cols = static_cast<int>(columns.size()), rows = static_cast<int>(scenes.size());
    Image sheet(cols * width + (cols + 1) * gap, rows * height + (rows + 1) * gap, 255);
    for (int c = 0; c < cols; ++c) {
      for (int r = 0; r < rows; ++r) {
        blit(columns[c][r], sheet, gap + c * (width + gap), gap + r * (height + gap));
      }
    }
    const std::string file = (fs::path(rq.out_dir) / "fig07.png").string();
    write_png(file, sheet);
    result.figure_files.push_back(file);
  }
  if (progress.figure_written) progress.figure_written(result);

  // ---- Video of the whole log ----
  if (!rq.video_path.empty()) {
    const double span = track->end() - track->start();
    const std::size_t frames = static_cast<std::size_t>(std::floor(span * rq.fps + 1e-9)) + 1;
    const int W = width * static_cast<int>(scenes.size());
    FfmpegPipe pipe(ffmpeg, rq.video_path, W, height, rq.fps);
    Image frame(W, height);
    const auto started = std::chrono::steady_clock::now();
    for (std::size_t k = 0; k < frames; ++k) {
      const double t = std::min(track->start() + static_cast<double>(k) / rq.fps, track->end());
      const std::vector<Image> parts = render_scenes(scenes, *track, t, time_label(t, 2), target_view);
      for (std::size_t s = 0; s < parts.size(); ++s) {
        blit(parts[s], frame, static_cast<int>(s) * width, 0);
      }
      pipe.write(frame);
      if (progress.video_frame) progress.video_frame(k + 1, frames);
    }
    pipe.finish();
    result.video_wall_s =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - started).count();
    result.video_frames = frames;
    result.video_width = W;
    result.video_height = height;
  }
  return result;
}

}  // namespace spacehil::mujoco
