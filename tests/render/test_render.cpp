// Offscreen rendering (mujoco/render): image size, content (the robot's pixels measured by rendering
// with and without it), determinism, sensitivity to the configuration, the framing, the
// satellite's ghost, PNG files read back by an independent decoder (Pillow under Debian's
// /usr/bin/python3), and errors.
#include <gtest/gtest.h>
#include <unistd.h>

#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <limits>
#include <memory>
#include <numeric>
#include <set>
#include <sstream>
#include <string>

#include "spacehil/mujoco/render.hpp"
#include "spacehil/model/builtin.hpp"
#include "support/cli.hpp"

namespace spacehil {
namespace {

namespace fs = std::filesystem;
constexpr double kDeg = 3.14159265358979323846 / 180.0;

// Small frames keep the suite quick (OSMesa renders in software); one test uses 640x480.
mujoco::RenderOptions small(bool shadows = true) {
  mujoco::RenderOptions o;
  o.width = 160;
  o.height = 120;
  // The robot mask below compares frames with and without the robot: a shadow or a reflection
  // would count floor pixels as the robot's.
  o.shadows = shadows;
  o.reflections = shadows;
  return o;
}

FixedBaseModel testbed_model() {
  FixedBaseModel m;
  m.arm = builtin::iiwa14_paper();
  return m;
}

VectorJ theta0() { return builtin::paper_scenario().theta_initial; }

VectorJ theta_other() {
  VectorJ th = theta0();
  th[1] -= 60 * kDeg;  // shoulder
  th[3] -= 40 * kDeg;  // elbow
  return th;
}

// Frames the robot over the given configurations, as `spacehil render` does.
void frame(mujoco::SceneRenderer& r, const std::vector<VectorJ>& configs) {
  std::vector<Vector3d> pts;
  for (const VectorJ& th : configs) {
    r.set_configuration(th);
    r.append_bounds(pts);
  }
  r.set_camera(mujoco::fit_camera(pts, mujoco::default_view(mujoco::SceneKind::Testbed), r.options().fovy_deg,
                              double(r.options().width) / r.options().height));
}

std::size_t differing_pixels(const mujoco::Image& a, const mujoco::Image& b, int threshold = 8) {
  std::size_t n = 0;
  for (std::size_t p = 0; p + 2 < a.rgb.size(); p += 3) {
    int d = 0;
    for (int c = 0; c < 3; ++c) d = std::max(d, std::abs(int(a.rgb[p + c]) - int(b.rgb[p + c])));
    if (d > threshold) ++n;
  }
  return n;
}

std::size_t distinct_colours(const mujoco::Image& img) {
  std::set<std::uint32_t> c;
  for (std::size_t p = 0; p + 2 < img.rgb.size(); p += 3) {
    c.insert(std::uint32_t(img.rgb[p]) << 16 | std::uint32_t(img.rgb[p + 1]) << 8 | img.rgb[p + 2]);
  }
  return c.size();
}

std::string temp_file(const std::string& name) {
  const fs::path dir =
      fs::temp_directory_path() / ("spacehil_render_" + std::to_string(::getpid()));
  fs::create_directories(dir);
  return (dir / name).string();
}

class RemoveTempFiles : public testing::Environment {
 public:
  void TearDown() override {
    std::error_code ec;
    fs::remove_all(fs::temp_directory_path() / ("spacehil_render_" + std::to_string(::getpid())),
                   ec);
  }
};
[[maybe_unused]] testing::Environment* const kRemoveTempFiles =
    testing::AddGlobalTestEnvironment(new RemoveTempFiles);

TEST(Render, TestbedFrameHasTheRequestedSizeAndShowsTheRobot) {
  mujoco::RenderOptions o;  // the paper's 640x480
  mujoco::SceneRenderer r(testbed_model(), o);
  frame(r, {theta0()});
  const mujoco::Image img = r.render("t = 0.0 s");
  ASSERT_EQ(img.width, 640);
  ASSERT_EQ(img.height, 480);
  ASSERT_EQ(img.rgb.size(), 640u * 480u * 3u);
  // Floor checker, sky gradient, shading of the capsules: many colours, not a blank frame.
  EXPECT_GT(distinct_colours(img), 500u);
  // The robot alone (no shadow) against the same scene without it: a framed arm covers a few
  // per cent of the frame, neither nothing nor everything.
  mujoco::SceneRenderer plain(testbed_model(), [] {
    mujoco::RenderOptions p;
    p.shadows = p.reflections = false;
    return p;
  }());
  plain.set_camera(r.camera());
  plain.set_configuration(theta0());
  const double robot =
      double(differing_pixels(plain.render(), plain.render("", "", false))) / (640.0 * 480.0);
  EXPECT_GT(robot, 0.02) << "robot pixel fraction";
  EXPECT_LT(robot, 0.5) << "robot pixel fraction";
  // The robot is orange (mjcf.hpp's link colour): strongly red-over-blue pixels exist.
  std::size_t orange = 0;
  for (std::size_t p = 0; p + 2 < img.rgb.size(); p += 3) {
    if (img.rgb[p] > 150 && img.rgb[p] > img.rgb[p + 2] + 80) ++orange;
  }
  EXPECT_GT(double(orange) / (640.0 * 480.0), 0.01);
}

TEST(Render, SameConfigurationRendersIdenticallyDifferentOnesDiffer) {
  mujoco::SceneRenderer a(testbed_model(), small());
  frame(a, {theta0(), theta_other()});
  a.set_configuration(theta0());
  const mujoco::Image first = a.render("t = 1 s");
  a.set_configuration(theta_other());
  const mujoco::Image other = a.render("t = 1 s");
  a.set_configuration(theta0());
  const mujoco::Image again = a.render("t = 1 s");
  EXPECT_TRUE(first.rgb == again.rgb) << differing_pixels(first, again, 0) << " pixels changed";
  // A second renderer (its own OpenGL context) with the same camera gives the same pixels.
  mujoco::SceneRenderer b(testbed_model(), small());
  b.set_camera(a.camera());
  b.set_configuration(theta0());
  EXPECT_TRUE(b.render("t = 1 s").rgb == first.rgb);
  // A frame depends on its own camera only: the first frame after a camera change equals a
  // later one (MuJoCo places the headlight from the previous frame's camera unless told).
  mujoco::CameraView moved = a.camera();
  moved.azimuth_deg += 40.0;
  a.set_camera(moved);
  const mujoco::Image after_change = a.render("t = 1 s");
  EXPECT_TRUE(after_change.rgb == a.render("t = 1 s").rgb);
  a.set_camera(b.camera());
  EXPECT_TRUE(a.render("t = 1 s").rgb == first.rgb);
  // Moving the shoulder and elbow moves a good part of the arm.
  EXPECT_GT(differing_pixels(first, other), first.rgb.size() / 3 / 100);
  // The label is drawn at the top left, the caption at the bottom left: rows run top-down.
  const mujoco::Image bare = a.render(""), captioned = a.render("", "caption");
  std::size_t label_top = 0, label_bottom = 0, caption_top = 0, caption_bottom = 0;
  for (int y = 0; y < bare.height; ++y) {
    for (int x = 0; x < bare.width; ++x) {
      const bool top = y < bare.height / 2;
      if (std::abs(int(first.pixel(x, y)[1]) - int(bare.pixel(x, y)[1])) > 8)
        ++(top ? label_top : label_bottom);
      if (std::abs(int(captioned.pixel(x, y)[1]) - int(bare.pixel(x, y)[1])) > 8)
        ++(top ? caption_top : caption_bottom);
    }
  }
  EXPECT_GT(label_top, 20u);
  EXPECT_EQ(label_bottom, 0u);
  EXPECT_GT(caption_bottom, 20u);
  EXPECT_EQ(caption_top, 0u);
}

TEST(Render, FramingKeepsTheRobotInsideTheImage) {
  mujoco::SceneRenderer r(testbed_model(), small(false));
  const std::vector<VectorJ> configs{theta0(), theta_other(), VectorJ::Zero(7)};
  frame(r, configs);
  for (const VectorJ& th : configs) {
    r.set_configuration(th);
    const mujoco::Image with = r.render(), without = r.render("", "", false);
    int xmin = with.width, xmax = -1, ymin = with.height, ymax = -1;
    for (int y = 0; y < with.height; ++y) {
      for (int x = 0; x < with.width; ++x) {
        int d = 0;
        for (int c = 0; c < 3; ++c)
          d = std::max(d, std::abs(int(with.pixel(x, y)[c]) - int(without.pixel(x, y)[c])));
        if (d > 8) {
          xmin = std::min(xmin, x);
          xmax = std::max(xmax, x);
          ymin = std::min(ymin, y);
          ymax = std::max(ymax, y);
        }
      }
    }
    ASSERT_GE(xmax, 0) << "robot not visible";
    EXPECT_GT(xmin, 0);
    EXPECT_LT(xmax, with.width - 1);
    EXPECT_GT(ymin, 0);
    EXPECT_LT(ymax, with.height - 1);
  }
  // The upright arm (theta = 0, 1.3 m tall) spans most of the frame height: the fit is tight.
  r.set_configuration(VectorJ::Zero(7));
  const mujoco::Image with = r.render(), without = r.render("", "", false);
  int ymin = with.height, ymax = -1;
  for (int y = 0; y < with.height; ++y) {
    for (int x = 0; x < with.width; ++x) {
      if (std::abs(int(with.pixel(x, y)[0]) - int(without.pixel(x, y)[0])) > 8) {
        ymin = std::min(ymin, y);
        ymax = std::max(ymax, y);
      }
    }
  }
  EXPECT_GT(ymax - ymin, with.height / 2);
}

TEST(Render, SatelliteSceneFollowsThePoseAndDrawsTheGhost) {
  mujoco::SceneRenderer r(builtin::paper_system(), small());
  SatellitePose p0, p1;
  p1.r_s_ine = Vector3d(0.05, -0.03, 0.02);
  p1.R_ine_sat =
      Eigen::AngleAxisd(25 * kDeg, Vector3d(0.2, 0.3, 1).normalized()).toRotationMatrix();
  std::vector<Vector3d> pts;
  for (const SatellitePose& p : {p0, p1}) {
    r.set_configuration(p, theta0());
    r.append_bounds(pts);
  }
  r.set_camera(
      mujoco::fit_camera(pts, mujoco::default_view(mujoco::SceneKind::Satellite), 45.0, 160.0 / 120.0));
  r.set_configuration(p0, theta0());
  const mujoco::Image at0 = r.render();
  r.set_configuration(p1, theta0());
  const mujoco::Image at1 = r.render();
  EXPECT_GT(differing_pixels(at0, at1), 160u * 120u / 50u);
  r.set_ghost(p0);
  const mujoco::Image ghost = r.render();
  EXPECT_GT(differing_pixels(at1, ghost), 100u);
  // The ghost does not change the configuration drawn.
  r.clear_ghost();
  EXPECT_TRUE(r.render().rgb == at1.rgb);
  EXPECT_GT(distinct_colours(at1), 100u);
}

// A capture's target (docs/capture.md): the box drawn where it is set, as much of the frame as
// its size says, and gone again after clear_box().
TEST(Render, TargetBoxIsDrawnWhereSetAndCleared) {
  mujoco::SceneRenderer r(testbed_model(), small());
  frame(r, {theta0()});
  r.set_configuration(theta0());
  const mujoco::Image bare = r.render();
  const Vector3d centre = r.end_effector() + Vector3d(0.0, 0.0, 0.3);
  r.set_box(centre, Matrix3d::Identity(), Vector3d(0.1, 0.1, 0.1));
  const mujoco::Image small_box = r.render();
  r.set_box(centre, Matrix3d::Identity(), Vector3d(0.2, 0.2, 0.2));
  const mujoco::Image big_box = r.render();
  const std::size_t a = differing_pixels(bare, small_box), b = differing_pixels(bare, big_box);
  EXPECT_GT(a, 50u);
  EXPECT_GT(b, 2 * a);  // eight times the volume: about four times the area, less the robot's
  r.set_box(centre + Vector3d(0.0, 0.0, 50.0), Matrix3d::Identity(), Vector3d(0.1, 0.1, 0.1));
  EXPECT_LT(differing_pixels(bare, r.render()), a / 10);  // far out of view
  r.clear_box();
  EXPECT_EQ(differing_pixels(bare, r.render()), 0u);
}

TEST(Render, PngIsReadBackExactlyByAnIndependentDecoder) {
  mujoco::SceneRenderer r(testbed_model(), small());
  frame(r, {theta0()});
  const mujoco::Image img = r.render("t = 0.0 s");
  const std::string path = temp_file("frame.png");
  mujoco::write_png(path, img);
  std::ifstream f(path, std::ios::binary);
  char magic[8] = {};
  f.read(magic, 8);
  EXPECT_EQ(std::string(magic, 8), std::string("\x89PNG\r\n\x1a\n", 8));
  // Pillow's own PNG decoder: size, mode, and a checksum of every byte.
  const std::string got = spacehil::test::shell_output(
      "/usr/bin/python3 -c \"import sys; from PIL import Image; im = Image.open(sys.argv[1]); "
      "im.load(); b = im.tobytes(); print(im.size[0], im.size[1], im.mode, sum(b), "
      "sum(i * v for i, v in enumerate(b[:30000])))\" '" +
      path + "' 2>&1");
  const std::uint64_t sum = std::accumulate(img.rgb.begin(), img.rgb.end(), std::uint64_t{0});
  std::uint64_t weighted = 0;
  for (std::size_t i = 0; i < std::min<std::size_t>(30000, img.rgb.size()); ++i)
    weighted += i * img.rgb[i];
  std::ostringstream want;
  want << "160 120 RGB " << sum << ' ' << weighted << '\n';
  EXPECT_EQ(got, want.str());
}

TEST(Render, CompositeBlitPlacesAndClips) {
  mujoco::Image a(4, 3, 10), sheet(10, 5, 255);
  mujoco::blit(a, sheet, 2, 1);
  EXPECT_EQ(sheet.pixel(2, 1)[0], 10);
  EXPECT_EQ(sheet.pixel(5, 3)[2], 10);
  EXPECT_EQ(sheet.pixel(6, 1)[0], 255);
  EXPECT_EQ(sheet.pixel(1, 1)[0], 255);
  mujoco::blit(a, sheet, 8, 3);  // clipped at the right and bottom edges, no overrun
  EXPECT_EQ(sheet.pixel(9, 4)[1], 10);
  mujoco::blit(a, sheet, -3, -2);
  EXPECT_EQ(sheet.pixel(0, 0)[0], 10);
}

TEST(Render, ErrorsNameWhatIsWrong) {
  mujoco::RenderOptions bad;
  bad.width = 0;
  try {
    mujoco::SceneRenderer r(testbed_model(), bad);
    FAIL() << "no error for a 0-pixel image";
  } catch (const mujoco::RenderError& e) {
    EXPECT_NE(std::string(e.what()).find("0x480"), std::string::npos) << e.what();
  }
  mujoco::SceneRenderer r(testbed_model(), small());
  EXPECT_THROW(r.set_configuration(VectorJ::Zero(6)), std::invalid_argument);
  VectorJ nan = theta0();
  nan[2] = std::numeric_limits<double>::quiet_NaN();
  EXPECT_THROW(r.set_configuration(nan), std::invalid_argument);
  EXPECT_THROW(r.set_configuration(SatellitePose{}, theta0()), std::logic_error);
  EXPECT_THROW(r.set_ghost(SatellitePose{}), std::logic_error);
  try {
    mujoco::write_png("/nonexistent_dir/x.png", r.render());
    FAIL() << "no error for an unwritable file";
  } catch (const mujoco::RenderError& e) {
    EXPECT_NE(std::string(e.what()).find("/nonexistent_dir/x.png"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace spacehil
