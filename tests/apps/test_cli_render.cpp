// `spacehil render RUN.h5 --out DIR ...` run as a user runs it: figure 7 frames and the composite
// decoded by an independent reader (Pillow under /usr/bin/python3), determinism of the files,
// times outside the log, bad logs, the video checked by ffprobe, a missing or failing ffmpeg.
#include <gtest/gtest.h>
#include <unistd.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

#include "support/cli.hpp"

namespace {

namespace fs = std::filesystem;
using spacehil::test::CliRun;
using spacehil::test::run_cli;

fs::path temp_dir() {
  return fs::temp_directory_path() / ("spacehil_cli_render_" + std::to_string(::getpid()));
}

std::string q(const fs::path& p) { return "'" + p.string() + "'"; }

std::string bytes(const fs::path& p) {
  std::ifstream f(p, std::ios::binary);
  std::stringstream ss;
  ss << f.rdbuf();
  return ss.str();
}

// One line per file: "<name> <width> <height> <mode> <distinct colours> <stddev of green>".
std::string decode(const std::vector<fs::path>& files) {
  std::string cmd =
      "/usr/bin/python3 -c \"import sys, os\nfrom PIL import Image, ImageStat\nfor p in "
      "sys.argv[1:]:\n  im = Image.open(p); im.load()\n  c = im.getcolors(im.size[0] * "
      "im.size[1])\n  "
      "print(os.path.basename(p), im.size[0], im.size[1], im.mode, len(c) if c else 0, "
      "int(ImageStat.Stat(im).stddev[1]))\"";
  for (const fs::path& f : files) cmd += " " + q(f);
  return spacehil::test::shell_output(cmd + " 2>&1");
}

// Logs of the paper's scenario (satellite, arm, start, target, 20 s) on the ideal test-bed at
// 100 Hz: a twentieth of the paper run's records, so each test process (ctest runs every test
// in its own) makes the logs it needs in well under a second.
fs::path make_log(const std::string& name, const std::string& extra) {
  const fs::path dir = temp_dir() / name;
  const fs::path log = dir / "render_test.h5";
  if (fs::exists(log)) return log;
  fs::create_directories(dir);
  std::ofstream(dir / "scenario.yaml") << "name: render_test\ntestbed:\n  kind: ideal\n"
                                          "control_period_s: 0.01\n";
  const CliRun r = run_cli("run " + q(dir / "scenario.yaml") + " --quiet --out " + q(dir) + extra);
  EXPECT_EQ(r.exit_code, 0) << r.err;
  return log;
}

class CliRender : public testing::Test {
 protected:
  static void TearDownTestSuite() {
    std::error_code ec;
    fs::remove_all(temp_dir(), ec);
  }
  static fs::path paper_log() { return make_log("paper", ""); }               // 0 .. 20 s
  static fs::path short_log() { return make_log("short", " --duration 2"); }  // 0 .. 2 s
};

TEST_F(CliRender, PaperTimesGiveFigureSevenFramesAndComposite) {
  const fs::path out = temp_dir() / "fig";
  const CliRun r =
      run_cli("render " + q(paper_log()) + " --out " + q(out) + " --width 320 --height 240");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  std::vector<fs::path> files;
  std::string want;
  for (const char* t : {"00.0", "06.6", "13.3", "20.0"}) {
    for (const char* scene : {"testbed", "satellite"}) {
      const std::string name = std::string("fig07_") + scene + "_t" + t + ".png";
      files.push_back(out / name);
      EXPECT_NE(r.out.find(name), std::string::npos) << r.out;
    }
  }
  files.push_back(out / "fig07.png");
  const std::string got = decode(files);
  std::istringstream lines(got);
  std::string name, mode;
  int w = 0, h = 0, colours = 0, stddev = 0, count = 0;
  while (lines >> name >> w >> h >> mode >> colours >> stddev) {
    ++count;
    SCOPED_TRACE(name);
    EXPECT_EQ(mode, "RGB");
    if (name == "fig07.png") {
      // 4 columns and 2 rows of 320x240 with 6-pixel gaps.
      EXPECT_EQ(w, 4 * 320 + 5 * 6);
      EXPECT_EQ(h, 2 * 240 + 3 * 6);
    } else {
      EXPECT_EQ(w, 320);
      EXPECT_EQ(h, 240);
    }
    EXPECT_GT(colours, 300) << "too few colours: blank or flat frame";
    EXPECT_GT(stddev, 5) << "no contrast";
  }
  EXPECT_EQ(count, 9) << got;
}

TEST_F(CliRender, FilesAreDeterministicAndFollowTheMotion) {
  const std::string common =
      "render " + q(paper_log()) + " --scene testbed --width 160 --height 120";
  ASSERT_EQ(run_cli(common + " --times 0,20 --out " + q(temp_dir() / "d1")).exit_code, 0);
  ASSERT_EQ(run_cli(common + " --times 20 --out " + q(temp_dir() / "d2")).exit_code, 0);
  const std::string a = bytes(temp_dir() / "d1" / "fig07_testbed_t20.0.png");
  ASSERT_FALSE(a.empty());
  // (Compared as booleans: gtest would print both PNGs byte by byte.)
  EXPECT_TRUE(a == bytes(temp_dir() / "d2" / "fig07_testbed_t20.0.png"))
      << "the same time rendered first and second gives different files";
  EXPECT_FALSE(a == bytes(temp_dir() / "d1" / "fig07_testbed_t00.0.png"));
  EXPECT_FALSE(fs::exists(temp_dir() / "d1" / "fig07_satellite_t20.0.png"));
  // Times that need more than one decimal keep them in the names.
  const CliRun r = run_cli(common + " --times 0.25 --out " + q(temp_dir() / "d3"));
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_TRUE(fs::exists(temp_dir() / "d3" / "fig07_testbed_t00.250.png")) << r.out;
}

TEST_F(CliRender, TimeOutsideTheLogIsAClearError) {
  const CliRun r =
      run_cli("render " + q(paper_log()) + " --out " + q(temp_dir() / "bad_t") + " --times 0,25");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("t = 25.000 s"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("from 0.000 to 20.000 s"), std::string::npos) << r.err;
  EXPECT_FALSE(fs::exists(temp_dir() / "bad_t" / "fig07.png"));
  const CliRun neg =
      run_cli("render " + q(short_log()) + " --out " + q(temp_dir() / "bad_t") + " --times=-0.5");
  EXPECT_EQ(neg.exit_code, 2);
  EXPECT_NE(neg.err.find("t = -0.500 s"), std::string::npos) << neg.err;
  EXPECT_NE(neg.err.find("to 2.000 s"), std::string::npos) << neg.err;
  const CliRun twice =
      run_cli("render " + q(short_log()) + " --out " + q(temp_dir() / "bad_t") + " --times 1,1.0");
  EXPECT_EQ(twice.exit_code, 2);
  EXPECT_NE(twice.err.find("1.0 s is given twice"), std::string::npos) << twice.err;
  EXPECT_FALSE(fs::exists(temp_dir() / "bad_t"));  // checked before anything is written
}

// Without --times a log shorter than the paper's 20 s (an emulation or capture run) gets frames
// at its start, thirds and end, as `spacehil report` draws it, not an error about t = 6.6 s.
TEST_F(CliRender, ShortLogWithoutTimesGetsItsStartThirdsAndEnd) {
  const fs::path out = temp_dir() / "short_default";
  const CliRun r = run_cli("render " + q(short_log()) + " --out " + q(out) +
                           " --scene testbed --width 64 --height 48");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.out.find("4 times x 1 scene"), std::string::npos) << r.out;
  for (const char* t : {"00.000", "00.667", "01.333", "02.000"})
    EXPECT_TRUE(fs::exists(out / (std::string("fig07_testbed_t") + t + ".png"))) << t << "\n" << r.out;
}

TEST_F(CliRender, BadOrTruncatedLogIsAClearError) {
  const fs::path text = temp_dir() / "not_a_log.h5";
  std::ofstream(text) << "hello\n";
  const CliRun r = run_cli("render " + q(text) + " --out " + q(temp_dir() / "bad"));
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("not_a_log.h5"), std::string::npos) << r.err;
  const CliRun missing =
      run_cli("render " + q(temp_dir() / "missing.h5") + " --out " + q(temp_dir() / "bad"));
  EXPECT_EQ(missing.exit_code, 2);
  EXPECT_NE(missing.err.find("missing.h5"), std::string::npos) << missing.err;
  // The first 4 kB of a real log: an HDF5 superblock, but no readable run log.
  const fs::path cut = temp_dir() / "truncated.h5";
  {
    const std::string all = bytes(short_log());
    std::ofstream(cut, std::ios::binary) << all.substr(0, 4096);
  }
  const CliRun t = run_cli("render " + q(cut) + " --out " + q(temp_dir() / "bad"));
  EXPECT_EQ(t.exit_code, 2) << t.err;
  EXPECT_NE(t.err.find("truncated.h5"), std::string::npos) << t.err;
  EXPECT_EQ(t.err.find("unexpected"), std::string::npos) << t.err;
  const CliRun scene =
      run_cli("render " + q(short_log()) + " --out " + q(temp_dir() / "bad") + " --scene moon");
  EXPECT_EQ(scene.exit_code, 2);
}

TEST_F(CliRender, VideoHasOneFramePerStepOfTheWholeRun) {
  const fs::path video = temp_dir() / "vid" / "run.mp4";
  const CliRun r = run_cli("render " + q(short_log()) + " --out " + q(temp_dir() / "vid") +
                           " --times 1 --width 96 --height 64 --video " + q(video) + " --fps 5");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  // 2 s at 5 fps, both ends included: 11 frames, the two scenes side by side.
  const std::string probe = spacehil::test::shell_output(
      "ffprobe -v error -count_frames -select_streams v:0 -show_entries "
      "stream=codec_name,width,height,nb_read_frames -of default=nw=1 " +
      q(video) + " 2>&1");
  EXPECT_NE(probe.find("codec_name=h264"), std::string::npos) << probe;
  EXPECT_NE(probe.find("width=192"), std::string::npos) << probe;
  EXPECT_NE(probe.find("height=64"), std::string::npos) << probe;
  EXPECT_NE(probe.find("nb_read_frames=11"), std::string::npos) << probe;
  EXPECT_NE(r.out.find("11 frames"), std::string::npos) << r.out;
  // An odd size is padded to the even one H.264 (yuv420p) needs.
  const fs::path odd = temp_dir() / "vid" / "odd.mp4";
  ASSERT_EQ(run_cli("render " + q(short_log()) + " --out " + q(temp_dir() / "vid") +
                    " --times 1 --scene testbed --width 95 --height 63 --fps 2 --video " + q(odd))
                .exit_code,
            0);
  const std::string p2 = spacehil::test::shell_output(
      "ffprobe -v error -count_frames -show_entries "
      "stream=width,height,nb_read_frames -of default=nw=1 " +
      q(odd));
  EXPECT_NE(p2.find("width=96"), std::string::npos) << p2;
  EXPECT_NE(p2.find("height=64"), std::string::npos) << p2;
  EXPECT_NE(p2.find("nb_read_frames=5"), std::string::npos) << p2;
}

TEST_F(CliRender, MissingOrFailingFfmpegIsReported) {
  const std::string args = "render " + q(short_log()) + " --out " + q(temp_dir() / "noff") +
                           " --times 1 --width 64 --height 48 --fps 2 --video " +
                           q(temp_dir() / "noff" / "x.mp4");
  const std::string saved_path = std::getenv("PATH") != nullptr ? std::getenv("PATH") : "";
  ::setenv("PATH", "/nonexistent", 1);
  const CliRun missing = run_cli(args);
  ::setenv("PATH", saved_path.c_str(), 1);
  EXPECT_EQ(missing.exit_code, 2);
  EXPECT_NE(missing.err.find("ffmpeg not found"), std::string::npos) << missing.err;
  // An "ffmpeg" that exits at once with status 1: the broken pipe must not kill us.
  ::setenv("SPACEHIL_FFMPEG", "/bin/false", 1);
  const CliRun failing = run_cli(args);
  ::unsetenv("SPACEHIL_FFMPEG");
  EXPECT_EQ(failing.exit_code, 1);
  EXPECT_NE(failing.err.find("ffmpeg failed"), std::string::npos) << failing.err;
  EXPECT_NE(failing.err.find("exit status 1"), std::string::npos) << failing.err;
}

TEST_F(CliRender, MissingMeshIsBadInputNamingFileAndLink) {
  // A one-joint URDF arm whose visual names a mesh next to it that is not there: the run does
  // not need it, the render does.
  const fs::path dir = temp_dir() / "mesh";
  fs::create_directories(dir);
  std::ofstream(dir / "arm.urdf")
      << R"(<robot name="r"><link name="base"/>
  <link name="arm"><inertial><origin xyz="0.2 0 0"/><mass value="1"/>
  <inertia ixx="0.01" ixy="0" ixz="0" iyy="0.01" iyz="0" izz="0.01"/></inertial>
  <visual><geometry><mesh filename="meshes/arm.stl"/></geometry></visual></link>
  <link name="tip"/>
  <joint name="j" type="continuous"><parent link="base"/><child link="arm"/><axis xyz="0 0 1"/></joint>
  <joint name="t" type="fixed"><parent link="arm"/><child link="tip"/><origin xyz="0.4 0 0"/></joint>
  </robot>)";
  std::ofstream(dir / "scenario.yaml")
      << "name: mesh\ntestbed: {kind: ideal}\nduration_s: 0.1\n"
         "robot: {urdf: arm.urdf, base_link: base, tip_link: tip}\n"
         "initial: {theta_deg: [10]}\ndesired: {r_ee_m: [0, 0.1, 0.3], Theta_ee_deg: [0, 0, 0]}\n";
  const CliRun run = run_cli("run " + q(dir / "scenario.yaml") + " --quiet --out " + q(dir));
  ASSERT_EQ(run.exit_code, 0) << run.err;
  const CliRun r = run_cli("render " + q(dir / "mesh.h5") + " --out " + q(dir / "fig") +
                           " --times 0 --width 64 --height 48");
  EXPECT_EQ(r.exit_code, 2) << r.err;
  EXPECT_NE(r.err.find("mesh 'meshes/arm.stl' of link 'arm' not found"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find((dir / "meshes" / "arm.stl").string()), std::string::npos) << r.err;
}

}  // namespace

namespace {

// Pixels that differ between two PNGs of the same size (Pillow).
int differing_pixels(const fs::path& a, const fs::path& b) {
  const std::string out = spacehil::test::shell_output(
      "/usr/bin/python3 -c \"import sys\nfrom PIL import Image, ImageChops\na = "
      "Image.open(sys.argv[1]).convert('RGB'); b = Image.open(sys.argv[2]).convert('RGB')\nd = "
      "ImageChops.difference(a, b).convert('L').point(lambda v: 255 if v else 0)\n"
      "print(sum(1 for v in d.getdata() if v))\" " + q(a) + " " + q(b) + " 2>&1");
  try {
    return std::stoi(out);
  } catch (...) {
    ADD_FAILURE() << out;
    return -1;
  }
}

// An emulation on the ideal robot (no external torque: the arm moves alike in every log), 1 s
// at 1 kHz, with a contact mock-up 0.1 m below the tip when `mockup`, moving when `motion` (a
// flow mapping's entry) is given.
fs::path emulation_log(const std::string& name, bool mockup, const std::string& motion = "") {
  const fs::path dir = temp_dir() / name;
  fs::create_directories(dir);
  std::ofstream(dir / "scenario.yaml")
      << "name: render_emulation\nrobot: iiwa14\n"
         "initial: {theta_deg: [-26.25, 65.96, 0.72, 67.57, -63.15, -2.56, 140.79]}\n"
         "desired: {r_ee_m: [0.926715, 0.122972, 0.357988], Theta_ee_deg: [-91.269054, -38.384355, -92.264062]}\n"
         "testbed:\n  kind: ideal\n"
      << (mockup ? "  mockup: {center_m: [-0.327988, 0.162972, 0.956715], half_extents_m: [0.15, 0.15, 0.05]" + motion + "}\n"
                 : std::string())
      << "emulation: {controller: jt, external_torque: none}\nduration_s: 1\ncontrol_period_s: 0.001\n";
  const CliRun r = run_cli("run " + q(dir / "scenario.yaml") + " --quiet --out " + q(dir));
  EXPECT_EQ(r.exit_code, 0) << r.err;
  return dir / "render_emulation.h5";
}

fs::path render_log(const fs::path& log, const std::string& name) {
  const fs::path out = temp_dir() / ("fig_" + name);
  const CliRun r = run_cli("render " + q(log) + " --times 0,1 --width 160 --height 120 --out " + q(out));
  EXPECT_EQ(r.exit_code, 0) << r.err;
  return out;
}

}  // namespace

// An emulation's contact mock-up (docs/emulation.md) is drawn in both scenes: where the scenario
// fixes it, and where a moving one's free body has carried it. At t = 0 the moving one sits where
// the fixed one does (the same pixels, reached through the free body, the inertial frame and
// back); a second later it has moved on (0.2 m/s towards the tip, turning at 30 deg/s).
TEST_F(CliRender, EmulationMockupIsDrawnFixedAndMoving) {
  const fs::path none = render_log(emulation_log("emu_none", false), "none");
  const fs::path fixed = render_log(emulation_log("emu_fixed", true), "fixed");
  const fs::path moving =
      render_log(emulation_log("emu_moving", true, ", motion: {velocity_m_s: [0, 0, 0.2], omega_deg_s: [0, 0, 30]}"), "moving");
  for (const char* scene : {"testbed", "satellite"}) {
    SCOPED_TRACE(scene);
    const std::string t0 = std::string("fig07_") + scene + "_t00.0.png", t1 = std::string("fig07_") + scene + "_t01.0.png";
    const int drawn = differing_pixels(none / t0, fixed / t0);
    EXPECT_GT(drawn, 300) << "the fixed mock-up is not drawn";
    EXPECT_LT(differing_pixels(fixed / t0, moving / t0), 10);
    EXPECT_GT(differing_pixels(fixed / t1, moving / t1), drawn / 5) << "the moving mock-up did not move";
    // The fixed one stays on the arm base: it moves with the satellite in the satellite scene only.
    EXPECT_GT(differing_pixels(none / t1, fixed / t1), 300);
  }
}
