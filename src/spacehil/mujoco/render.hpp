#pragma once
// Offscreen rendering of our MuJoCo models (the paper's figure 7: camera frames of the robot).
//
// No display is needed: each SceneRenderer owns a Mesa OSMesa (software) OpenGL context and
// renders into MuJoCo's offscreen framebuffer; pixels are read back as RGB. This is the only
// translation unit that touches OpenGL / OSMesa (library spacehil_render), so nothing else in
// the project links GL.
//
// Two scenes, both generated from the same models the loop uses (mujoco::mjcf_from_model with its
// massless visual geoms: a capsule per link, a box for the satellite whose inertia matches it):
//   Testbed:   the fixed-base arm on a floor in the lab (checker floor, light sky, pedestal
//              under the base, a key light that casts shadows), qpos = theta;
//   Satellite: the free-floating satellite + arm of the model plant in space (dark sky, no
//              floor), qpos = [r_s_ine; q(R_ine_sat) (w,x,y,z); theta]; optionally a
//              translucent "ghost" of the satellite at a reference pose (its pose at t = 0), so
//              that the satellite's drift and rotation are visible in a still frame.
// The robot's geoms are in geom group 1 (mjcf.hpp), the floor and pedestal in 0 and 2; the
// camera is MuJoCo's free camera (lookat, distance, azimuth, elevation), fixed for a sequence.
//
// Determinism: Mesa's software rasteriser is deterministic, so the same configuration, camera
// and options give the same pixels (tested).
// Thread safety: one SceneRenderer per thread; render() makes its context current.
#include <cstdint>
#include <memory>
#include <stdexcept>
#include <string>
#include <vector>

#include "spacehil/model/data.hpp"
#include "spacehil/model/model.hpp"

namespace spacehil::mujoco {

// Rendering or image I/O failed (no OpenGL context, bad size, unwritable file); the message
// says which.
class RenderError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// 8-bit RGB image, rows from the top, 3 bytes per pixel, no padding.
struct Image {
  int width = 0;
  int height = 0;
  std::vector<std::uint8_t> rgb;

  Image() = default;
  Image(int w, int h, std::uint8_t fill = 0);
  std::uint8_t* pixel(int x, int y) {
    return rgb.data() + 3 * (static_cast<std::size_t>(y) * width + x);
  }
  const std::uint8_t* pixel(int x, int y) const {
    return rgb.data() + 3 * (static_cast<std::size_t>(y) * width + x);
  }
};

// Copies `src` into `dst` with its top-left corner at (x, y); clipped to dst.
void blit(const Image& src, Image& dst, int x, int y);
// Writes an 8-bit RGB PNG (libpng). Throws RenderError naming the file.
void write_png(const std::string& path, const Image& image);

// MuJoCo free camera (mjvCamera type mjCAMERA_FREE): it looks at `lookat` from `distance`,
// azimuth about the world z axis (deg, 90 = looking along +y), elevation (deg, negative = from
// above).
struct CameraView {
  Vector3d lookat = Vector3d::Zero();
  double distance = 3.0;
  double azimuth_deg = 90.0;
  double elevation_deg = -15.0;
};

enum class SceneKind { Testbed, Satellite };
// The boxes a scene can draw besides the robot: a capture's target, an emulation's mock-up.
enum class BoxKind : std::size_t { Target = 0, Mockup = 1 };

struct RenderOptions {
  int width = 640;  // pixels, 1..4096
  int height = 480;
  double fovy_deg = 45.0;   // vertical field of view of the free camera
  int samples = 4;          // multisample anti-aliasing of MuJoCo's offscreen buffer (0: off)
  bool shadows = true;      // shadow of the key light (the most expensive part in software)
  bool reflections = true;  // faint floor reflection (test-bed scene)
};

// Default viewpoints for an arm whose end effector lies, seen from above, in the direction of
// `reach` from its base (world frame; only x and y count): like the paper's camera inside the
// KUBE cell, the arm is seen from the front-side and slightly from above, base to the left,
// reaching to the right and a little towards the camera, so the bends of the arm show instead
// of lining up along the line of sight. A horizontal reach of zero length gives azimuth 90 deg
// (looking along +y).
CameraView default_view(SceneKind kind, const Vector3d& reach = Vector3d::UnitX());

// Camera at view.azimuth_deg / view.elevation_deg whose lookat and distance make every point
// visible in a frame of aspect width/height with vertical field of view fovy_deg, with
// `margin` (0.1 = 10 %) around them. Only view's angles are used.
CameraView fit_camera(const std::vector<Vector3d>& points, const CameraView& view, double fovy_deg,
                      double aspect, double margin = 0.12);

class SceneRenderer {
 public:
  // Throws RenderError if the OpenGL context cannot be created (the message says what OSMesa
  // or MuJoCo reported), std::runtime_error if MuJoCo rejects the model, ModelError on an
  // invalid model.
  SceneRenderer(const FixedBaseModel& testbed, const RenderOptions& options = {});
  SceneRenderer(const SystemModel& system, const RenderOptions& options = {});
  ~SceneRenderer();
  SceneRenderer(const SceneRenderer&) = delete;
  SceneRenderer& operator=(const SceneRenderer&) = delete;

  SceneKind kind() const;
  int n() const;  // arm joints
  const RenderOptions& options() const;

  // Configuration to draw. Testbed: theta only (the pose overload throws std::logic_error);
  // Satellite: the pose and theta. Throws std::invalid_argument on a wrong size or non-finite
  // value (naming it).
  void set_configuration(const VectorJ& theta);
  void set_configuration(const SatellitePose& pose, const VectorJ& theta);
  // Satellite scene: draw a translucent copy of the satellite body at `pose` in every later
  // frame (clear_ghost() removes it). Throws std::logic_error for the test-bed scene.
  void set_ghost(const SatellitePose& pose);
  void clear_ghost();
  // A box drawn in every later frame at a pose in the scene's world frame (a capture's target,
  // docs/capture.md, or an emulation's contact mock-up, docs/emulation.md: one of each kind);
  // clear_box() removes it. Hidden with the robot (render(robot = false)).
  void set_box(const Vector3d& center_world, const Matrix3d& R_world_box,
               const Vector3d& half_extents, BoxKind kind = BoxKind::Target);
  void clear_box(BoxKind kind = BoxKind::Target);

  // World positions of the arm's base frame and of the end-effector site in the current
  // configuration (for the choice of viewpoint).
  Vector3d arm_base() const;
  Vector3d end_effector() const;

  // Points bounding the robot's geoms in the current configuration (each geom's bounding sphere
  // as the 8 corners of its box), appended to `points`: the input of fit_camera().
  void append_bounds(std::vector<Vector3d>& points) const;

  void set_camera(const CameraView& view);
  const CameraView& camera() const;

  // Renders the current configuration. `label` (e.g. "t = 6.6 s") is drawn at the top left,
  // `caption` at the bottom left (empty: none). With robot = false the robot's geoms (group 1)
  // and the ghost are hidden, leaving floor and sky (tests measure the robot's pixels so).
  Image render(const std::string& label = "", const std::string& caption = "", bool robot = true);

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace spacehil::mujoco
