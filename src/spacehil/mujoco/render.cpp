#include "spacehil/mujoco/render.hpp"

// OSMesa before MuJoCo: osmesa.h pulls in GL/gl.h, which MuJoCo's headers do not need but
// whose types OSMesaMakeCurrent takes.
#include <GL/osmesa.h>
#include <mujoco/mujoco.h>
#include <png.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstring>
#include <numbers>
#include <stdexcept>

#include "spacehil/mujoco/mjcf.hpp"
#include "spacehil/mujoco/mujoco_model.hpp"

namespace spacehil::mujoco {
namespace {

constexpr double kDeg = std::numbers::pi / 180.0;
constexpr int kRobotGroup = 1;  // mjcf.hpp writes the robot's visual geoms in group 1
constexpr int kMaxSize = 4096;

// Scene dressing added to the generated MJCF: textures, materials and world geoms of the room
// (test-bed) or of space (satellite). Only rendering elements: no mass, no contacts, so the model
// stays the loop's model.
std::string scene_assets(SceneKind kind) {
  if (kind == SceneKind::Testbed) {
    return R"(  <asset>
    <texture name="sky" type="skybox" builtin="gradient" rgb1="0.78 0.82 0.88"
             rgb2="0.42 0.46 0.52" width="256" height="256"/>
    <texture name="floor" type="2d" builtin="checker" rgb1="0.46 0.47 0.50"
             rgb2="0.38 0.39 0.42" width="512" height="512"/>
    <material name="floor" texture="floor" texrepeat="6 6" reflectance="0.08" specular="0.1"/>
    <material name="pedestal" rgba="0.25 0.26 0.28 1" specular="0.3"/>
  </asset>
)";
  }
  // Space: a dark gradient with a sprinkling of stars (fixed in the world, so they also show the
  // camera does not move).
  return R"(  <asset>
    <texture name="sky" type="skybox" builtin="gradient" rgb1="0.06 0.08 0.14" rgb2="0 0 0"
             mark="random" random="0.0015" markrgb="0.9 0.9 0.9" width="512" height="512"/>
  </asset>
)";
}

std::string scene_worldbody(SceneKind kind, const FixedBaseModel* testbed) {
  std::string s;
  // Key light from the camera's side (front-left, above); it alone casts the shadow. The MJCF's
  // own "sun" (straight down) is kept as fill light with its shadow switched off after compiling.
  s += R"(    <light name="key" directional="true" castshadow="true" pos="-1 -3 4"
           dir="0.25 0.6 -0.76" diffuse="0.6 0.6 0.6" specular="0.2 0.2 0.2"/>
)";
  if (kind == SceneKind::Testbed) {
    // Infinite floor (size 0 0) at the base's mounting plane z = 0 of the world.
    s += R"(    <geom name="floor" type="plane" size="0 0 0.05" material="floor" contype="0"
          conaffinity="0" group="0"/>
)";
    if (testbed != nullptr) {
      const Eigen::Quaterniond q(testbed->R_ine_base);
      const Vector3d p = testbed->r_base_ine + testbed->R_ine_base * Vector3d(0.0, 0.0, 0.012);
      char buf[512];
      std::snprintf(buf, sizeof buf,
                    "    <geom name=\"pedestal\" type=\"cylinder\" size=\"0.13 0.012\" pos=\"%.9g "
                    "%.9g %.9g\" quat=\"%.9g %.9g %.9g %.9g\" material=\"pedestal\" contype=\"0\" "
                    "conaffinity=\"0\" group=\"2\"/>\n",
                    p.x(), p.y(), p.z(), q.w(), q.x(), q.y(), q.z());
      s += buf;
    }
  }
  return s;
}

// Inserts the dressing into the MJCF text mjcf_from_model wrote (its layout is ours and fixed:
// one <worldbody> line).
std::string dress_mjcf(std::string xml, SceneKind kind, const FixedBaseModel* testbed) {
  const std::string tag = "  <worldbody>\n";
  const std::size_t at = xml.find(tag);
  if (at == std::string::npos) throw RenderError("render: generated MJCF has no <worldbody>");
  xml.insert(at + tag.size(), scene_worldbody(kind, testbed));
  xml.insert(at, scene_assets(kind));
  return xml;
}

MjcfOptions render_mjcf_options() {
  MjcfOptions o;
  o.visual_geoms = true;
  o.file_shapes = true;  // the arm's own shapes (URDF visuals, meshes) where it has them
  o.read_collada = io::read_collada_mesh;  // .dae visuals, which MuJoCo cannot read
  o.motors = false;
  o.joint_limits = false;  // a logged angle must be drawn as logged, not clamped
  o.model_name = "spacehil_render";
  return o;
}

void check_options(const RenderOptions& o) {
  if (o.width < 1 || o.width > kMaxSize || o.height < 1 || o.height > kMaxSize) {
    throw RenderError("render: image size " + std::to_string(o.width) + "x" +
                      std::to_string(o.height) + " outside 1.." + std::to_string(kMaxSize));
  }
  if (!(o.fovy_deg > 1.0 && o.fovy_deg < 170.0)) {
    throw RenderError("render: fovy_deg must be in (1, 170), got " + std::to_string(o.fovy_deg));
  }
  if (o.samples < 0 || o.samples > 16) {
    throw RenderError("render: samples must be in 0..16, got " + std::to_string(o.samples));
  }
}

// Free-camera axes, as mjv_updateCamera computes them in MuJoCo 2.2.2.
void camera_axes(const CameraView& v, Vector3d& forward, Vector3d& up, Vector3d& right) {
  const double ca = std::cos(v.azimuth_deg * kDeg), sa = std::sin(v.azimuth_deg * kDeg);
  const double ce = std::cos(v.elevation_deg * kDeg), se = std::sin(v.elevation_deg * kDeg);
  forward = Vector3d(ce * ca, ce * sa, se);
  up = Vector3d(-se * ca, -se * sa, ce);
  right = forward.cross(up);
}

int font_scale(int height) {
  if (height >= 1000) return mjFONTSCALE_250;
  if (height >= 700) return mjFONTSCALE_200;
  if (height >= 400) return mjFONTSCALE_150;
  return mjFONTSCALE_100;
}

}  // namespace

// ---------------------------------------------------------------------------------------------
// Images

Image::Image(int w, int h, std::uint8_t fill)
    : width(w),
      height(h),
      rgb(3 * static_cast<std::size_t>(std::max(w, 0)) * std::max(h, 0), fill) {}

void blit(const Image& src, Image& dst, int x, int y) {
  const int x0 = std::max(x, 0), x1 = std::min(x + src.width, dst.width);
  if (x1 <= x0) return;
  for (int row = std::max(y, 0); row < std::min(y + src.height, dst.height); ++row) {
    std::memcpy(dst.pixel(x0, row), src.pixel(x0 - x, row - y),
                3 * static_cast<std::size_t>(x1 - x0));
  }
}

void write_png(const std::string& path, const Image& image) {
  if (image.width <= 0 || image.height <= 0 ||
      image.rgb.size() != 3 * static_cast<std::size_t>(image.width) * image.height) {
    throw RenderError("cannot write '" + path + "': image " + std::to_string(image.width) + "x" +
                      std::to_string(image.height) + " holds " + std::to_string(image.rgb.size()) +
                      " bytes");
  }
  // libpng's simplified API: no setjmp, errors come back in png.message.
  png_image png;
  std::memset(&png, 0, sizeof png);
  png.version = PNG_IMAGE_VERSION;
  png.width = static_cast<png_uint_32>(image.width);
  png.height = static_cast<png_uint_32>(image.height);
  png.format = PNG_FORMAT_RGB;
  const int ok =
      png_image_write_to_file(&png, path.c_str(), 0, image.rgb.data(), 3 * image.width, nullptr);
  const std::string message = png.message;
  png_image_free(&png);
  if (ok == 0) throw RenderError("cannot write '" + path + "': " + message);
}

// ---------------------------------------------------------------------------------------------
// Camera

CameraView default_view(SceneKind kind, const Vector3d& reach) {
  CameraView v;
  // Azimuth a looks along (cos a, sin a); the image's right is then (sin a, -cos a), which is
  // the reach direction phi for a = phi + 90 deg (a pure side view). 30 deg more turns the
  // camera towards the end effector's side.
  const double phi =
      std::hypot(reach.x(), reach.y()) > 1e-9 ? std::atan2(reach.y(), reach.x()) / kDeg : 0.0;
  v.azimuth_deg = phi + 120.0;
  // The satellite a little more from above, so that its top face and the ghost show.
  v.elevation_deg = kind == SceneKind::Testbed ? -14.0 : -24.0;
  return v;
}

CameraView fit_camera(const std::vector<Vector3d>& points, const CameraView& view, double fovy_deg,
                      double aspect, double margin) {
  CameraView v = view;
  if (points.empty()) return v;
  Vector3d lo = points.front(), hi = points.front();
  for (const Vector3d& p : points) {
    lo = lo.cwiseMin(p);
    hi = hi.cwiseMax(p);
  }
  v.lookat = 0.5 * (lo + hi);
  Vector3d f, u, r;
  camera_axes(v, f, u, r);
  const double tv = std::tan(0.5 * fovy_deg * kDeg) / (1.0 + margin);
  const double th = aspect * std::tan(0.5 * fovy_deg * kDeg) / (1.0 + margin);
  // Distance at which every point is inside the frustum about the current lookat.
  auto fit_distance = [&](const Vector3d& lookat) {
    double d = 0.0;
    for (const Vector3d& p : points) {
      const Vector3d q = p - lookat;
      d = std::max(d, std::max(std::abs(q.dot(r)) / th, std::abs(q.dot(u)) / tv) - q.dot(f));
    }
    return std::max(d, 1e-3);
  };
  // Perspective makes the bounding-box centre an off-centre image: shift lookat in the image
  // plane by the centre of the projected extents, a few times (it converges quickly).
  for (int iter = 0; iter < 4; ++iter) {
    const double d = fit_distance(v.lookat);
    double xmin = 1e300, xmax = -1e300, ymin = 1e300, ymax = -1e300;
    for (const Vector3d& p : points) {
      const Vector3d q = p - v.lookat;
      const double z = q.dot(f) + d;
      xmin = std::min(xmin, q.dot(r) / z);
      xmax = std::max(xmax, q.dot(r) / z);
      ymin = std::min(ymin, q.dot(u) / z);
      ymax = std::max(ymax, q.dot(u) / z);
    }
    v.lookat += d * (0.5 * (xmin + xmax) * r + 0.5 * (ymin + ymax) * u);
  }
  v.distance = fit_distance(v.lookat);
  return v;
}

// ---------------------------------------------------------------------------------------------
// Renderer

struct SceneRenderer::Impl {
  SceneKind kind = SceneKind::Testbed;
  RenderOptions options;
  MujocoModel mj;
  int satellite_body = -1;
  OSMesaContext gl = nullptr;
  std::vector<unsigned char> gl_buffer;  // OSMesa's window buffer (unused: we draw offscreen)
  mjrContext con{};
  mjvScene scn{};
  mjvOption opt{};
  mjvCamera cam{};
  CameraView view;
  std::vector<mjvGeom> ghost;
  std::array<bool, 2> box_visible{};  // by BoxKind
  std::array<mjvGeom, 2> box{};
  std::vector<unsigned char> pixels;

  Impl(SceneKind k, const RenderOptions& o, const std::string& xml)
      : kind(k), options(o), mj(xml) {}

  ~Impl() {
    if (gl != nullptr) {
      // mjr_freeContext deletes GL objects: the context must be current.
      OSMesaMakeCurrent(gl, gl_buffer.data(), GL_UNSIGNED_BYTE, options.width, options.height);
      mjr_freeContext(&con);
      OSMesaDestroyContext(gl);
    }
    mjv_freeScene(&scn);
  }

  void make_current() {
    if (OSMesaMakeCurrent(gl, gl_buffer.data(), GL_UNSIGNED_BYTE, options.width, options.height) ==
        0) {
      throw RenderError("render: OSMesaMakeCurrent failed");
    }
  }

  void init() {
    // Defaults first, so that the destructor may free them whatever throws below.
    mjv_defaultScene(&scn);
    mjr_defaultContext(&con);
    mjModel* m = mj.model();
    // Rendering settings live in the model (mjVisual); set them here rather than in the MJCF.
    m->vis.global.offwidth = options.width;
    m->vis.global.offheight = options.height;
    m->vis.global.fovy = static_cast<float>(options.fovy_deg);
    m->vis.quality.offsamples = options.samples;
    m->vis.quality.shadowsize = 2048;
    m->vis.headlight.ambient[0] = m->vis.headlight.ambient[1] = m->vis.headlight.ambient[2] = 0.3f;
    m->vis.headlight.diffuse[0] = m->vis.headlight.diffuse[1] = m->vis.headlight.diffuse[2] = 0.35f;
    m->vis.headlight.specular[0] = m->vis.headlight.specular[1] = m->vis.headlight.specular[2] =
        0.05f;
    // Fog-like haze would hide the satellite against black space; keep it in the room only.
    m->vis.map.haze = kind == SceneKind::Testbed ? 0.3f : 0.0f;
    for (int i = 0; i < m->nlight; ++i) {
      const char* name = mj_id2name(m, mjOBJ_LIGHT, i);
      if (name != nullptr && std::strcmp(name, "key") != 0) m->light_castshadow[i] = 0;
    }
    if (kind == SceneKind::Satellite) {
      satellite_body = m->jnt_bodyid[0];  // the free joint's body (MujocoModel checked layout)
    }

    gl = OSMesaCreateContextExt(OSMESA_RGBA, 24, 8, 8, nullptr);
    if (gl == nullptr) {
      throw RenderError(
          "render: OSMesaCreateContextExt failed (is Mesa's libOSMesa installed? "
          "Debian: libosmesa6)");
    }
    gl_buffer.assign(4 * static_cast<std::size_t>(options.width) * options.height, 0);
    make_current();
    mjv_defaultOption(&opt);
    for (int g = 0; g < mjNGROUP; ++g)
      opt.sitegroup[g] = 0;  // the ee site is not part of the robot
    mjv_makeScene(m, &scn, 2000);
    // MuJoCo reports a failure here (no framebuffer objects, ...) through mju_error, which
    // prints its message and exits; Mesa's llvmpipe supports all it needs.
    mjr_makeContext(m, &con, font_scale(options.height));
    mjr_setBuffer(mjFB_OFFSCREEN, &con);
    if (con.currentBuffer != mjFB_OFFSCREEN) {
      throw RenderError("render: MuJoCo's offscreen framebuffer is not available in this context");
    }
    if (con.offWidth < options.width || con.offHeight < options.height) {
      throw RenderError("render: offscreen buffer is " + std::to_string(con.offWidth) + "x" +
                        std::to_string(con.offHeight) + ", smaller than the image");
    }
    mjv_defaultCamera(&cam);
    cam.type = mjCAMERA_FREE;
    set_camera(default_view(kind));  // replaced by the caller's framing
    pixels.resize(3 * static_cast<std::size_t>(options.width) * options.height);
  }

  void set_camera(const CameraView& v) {
    view = v;
    for (int k = 0; k < 3; ++k) cam.lookat[k] = v.lookat[k];
    cam.distance = v.distance;
    cam.azimuth = v.azimuth_deg;
    cam.elevation = v.elevation_deg;
  }

  // Renders into `pixels` (bottom-up rows).
  void draw(const std::string& label, const std::string& caption, bool robot) {
    const int W = options.width, H = options.height;
    make_current();
    mjr_setBuffer(mjFB_OFFSCREEN, &con);
    opt.geomgroup[kRobotGroup] = robot ? 1 : 0;
    // mjv_updateScene places the headlight from scn.camera before it updates scn.camera from
    // cam, i.e. from the previous frame's camera: after a camera change the first frame would
    // be lit from the old viewpoint (a few pixels differ by 1-2 levels). Update the camera
    // first, so that a frame depends only on its own configuration and camera.
    mjv_updateCamera(mj.model(), mj.data(), &cam, &scn);
    mjv_updateScene(mj.model(), mj.data(), &opt, nullptr, &cam, mjCAT_ALL, &scn);
    if (robot) {
      for (const mjvGeom& g : ghost) {
        if (scn.ngeom >= scn.maxgeom) break;
        scn.geoms[scn.ngeom++] = g;
      }
      for (std::size_t b = 0; b < box.size(); ++b)
        if (box_visible[b] && scn.ngeom < scn.maxgeom) scn.geoms[scn.ngeom++] = box[b];
    }
    scn.flags[mjRND_SHADOW] = options.shadows ? 1 : 0;
    scn.flags[mjRND_REFLECTION] = options.reflections ? 1 : 0;
    const mjrRect viewport{0, 0, W, H};
    mjr_render(viewport, &scn, &con);
    if (!label.empty()) {
      mjr_overlay(mjFONT_BIG, mjGRID_TOPLEFT, viewport, label.c_str(), nullptr, &con);
    }
    if (!caption.empty()) {
      mjr_overlay(mjFONT_NORMAL, mjGRID_BOTTOMLEFT, viewport, caption.c_str(), nullptr, &con);
    }
    mjr_readPixels(pixels.data(), nullptr, viewport, &con);
  }

  // Positions of everything mjv_updateScene draws (geoms, lights) for the current qpos.
  void kinematics() {
    mj_kinematics(mj.model(), mj.data());
    mj_camlight(mj.model(), mj.data());
  }

  void check_theta(const VectorJ& theta) const {
    if (theta.size() != mj.n()) {
      throw std::invalid_argument("render: configuration has " + std::to_string(theta.size()) +
                                  " joint angles, the arm has " + std::to_string(mj.n()));
    }
    for (int i = 0; i < theta.size(); ++i) {
      if (!std::isfinite(theta[i])) {
        throw std::invalid_argument("render: joint angle " + std::to_string(i + 1) +
                                    " is not finite");
      }
    }
  }
};

SceneRenderer::SceneRenderer(const FixedBaseModel& testbed, const RenderOptions& options) {
  check_options(options);
  impl_ = std::make_unique<Impl>(
      SceneKind::Testbed, options,
      dress_mjcf(mjcf_from_model(testbed, render_mjcf_options()), SceneKind::Testbed, &testbed));
  impl_->init();
  set_configuration(VectorJ::Zero(testbed.arm.n));
}

SceneRenderer::SceneRenderer(const SystemModel& system, const RenderOptions& options) {
  check_options(options);
  impl_ = std::make_unique<Impl>(
      SceneKind::Satellite, options,
      dress_mjcf(mjcf_from_model(system, render_mjcf_options()), SceneKind::Satellite, nullptr));
  impl_->init();
  set_configuration(SatellitePose{}, VectorJ::Zero(system.arm.n));
}

SceneRenderer::~SceneRenderer() = default;

SceneKind SceneRenderer::kind() const { return impl_->kind; }
int SceneRenderer::n() const { return impl_->mj.n(); }
const RenderOptions& SceneRenderer::options() const { return impl_->options; }

void SceneRenderer::set_configuration(const VectorJ& theta) {
  if (impl_->kind != SceneKind::Testbed) {
    throw std::logic_error("render: the satellite scene needs the satellite pose too");
  }
  impl_->check_theta(theta);
  impl_->mj.set_state(theta, VectorJ::Zero(theta.size()));
  impl_->kinematics();
}

void SceneRenderer::set_configuration(const SatellitePose& pose, const VectorJ& theta) {
  if (impl_->kind != SceneKind::Satellite) {
    throw std::logic_error("render: the test-bed scene has no satellite pose");
  }
  impl_->check_theta(theta);
  if (!pose.r_s_ine.allFinite() || !pose.R_ine_sat.allFinite()) {
    throw std::invalid_argument("render: satellite pose is not finite");
  }
  impl_->mj.set_state(pose, theta, VectorV::Zero(6 + theta.size()));
  impl_->kinematics();
}

void SceneRenderer::set_ghost(const SatellitePose& pose) {
  Impl& s = *impl_;
  if (s.kind != SceneKind::Satellite) throw std::logic_error("render: no satellite to ghost");
  // Pose the model there, collect the satellite body's geoms as the scene would draw them, and
  // put the model back.
  mjData* d = s.mj.data();
  const std::vector<mjtNum> saved(d->qpos, d->qpos + s.mj.model()->nq);
  s.mj.set_state(pose, s.mj.joint_positions(), VectorV::Zero(s.mj.nv()));
  s.kinematics();
  s.make_current();
  mjv_updateScene(s.mj.model(), d, &s.opt, nullptr, &s.cam, mjCAT_ALL, &s.scn);
  s.ghost.clear();
  for (int i = 0; i < s.scn.ngeom; ++i) {
    mjvGeom g = s.scn.geoms[i];
    if (g.objtype != mjOBJ_GEOM || g.objid < 0) continue;
    if (s.mj.model()->geom_bodyid[g.objid] != s.satellite_body) continue;
    g.rgba[0] = 0.55f;
    g.rgba[1] = 0.75f;
    g.rgba[2] = 1.0f;
    g.rgba[3] = 0.22f;
    g.transparent = 1;
    g.objid = -1;  // decor: not selectable, not segmented
    g.objtype = mjOBJ_UNKNOWN;
    g.segid = -1;
    s.ghost.push_back(g);
  }
  std::copy(saved.begin(), saved.end(), d->qpos);
  s.kinematics();
}

void SceneRenderer::clear_ghost() { impl_->ghost.clear(); }

void SceneRenderer::set_box(const Vector3d& c, const Matrix3d& R, const Vector3d& half, BoxKind kind) {
  if (!c.allFinite() || !R.allFinite() || !half.allFinite())
    throw std::invalid_argument("render: the box pose or size is not finite");
  mjtNum size[3] = {half.x(), half.y(), half.z()};
  mjtNum pos[3] = {c.x(), c.y(), c.z()};
  mjtNum mat[9];
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) mat[3 * i + j] = R(i, j);  // row-major
  const float target_rgba[4] = {0.85f, 0.55f, 0.2f, 1.0f};
  const float mockup_rgba[4] = {0.6f, 0.6f, 0.3f, 1.0f};  // the test-bed scene's mock-up geom
  const float* rgba = kind == BoxKind::Mockup ? mockup_rgba : target_rgba;
  const auto b = static_cast<std::size_t>(kind);
  mjvGeom& g = impl_->box[b];
  mjv_initGeom(&g, mjGEOM_BOX, size, pos, mat, rgba);
  g.objtype = mjOBJ_UNKNOWN;
  g.objid = -1;
  g.segid = -1;
  impl_->box_visible[b] = true;
}

void SceneRenderer::clear_box(BoxKind kind) { impl_->box_visible[static_cast<std::size_t>(kind)] = false; }

Vector3d SceneRenderer::arm_base() const {
  const mjModel* m = impl_->mj.model();
  const mjData* d = impl_->mj.data();
  // The first hinge's body is link 1; its parent is the arm-base body (mjcf.hpp layout).
  const int first_hinge = impl_->kind == SceneKind::Satellite ? 1 : 0;
  const int base = m->body_parentid[m->jnt_bodyid[first_hinge]];
  return Vector3d(d->xpos[3 * base], d->xpos[3 * base + 1], d->xpos[3 * base + 2]);
}

Vector3d SceneRenderer::end_effector() const {
  const int site = impl_->mj.ee_site();
  if (site < 0) throw std::logic_error("render: the model has no end-effector site");
  const double* p = impl_->mj.data()->site_xpos + 3 * site;
  return Vector3d(p[0], p[1], p[2]);
}

void SceneRenderer::append_bounds(std::vector<Vector3d>& points) const {
  const mjModel* m = impl_->mj.model();
  const mjData* d = impl_->mj.data();
  for (int g = 0; g < m->ngeom; ++g) {
    if (m->geom_group[g] != kRobotGroup) continue;
    const Vector3d c(d->geom_xpos[3 * g], d->geom_xpos[3 * g + 1], d->geom_xpos[3 * g + 2]);
    const double rb = m->geom_rbound[g];
    for (int corner = 0; corner < 8; ++corner) {
      points.push_back(
          c + rb * Vector3d((corner & 1) ? 1 : -1, (corner & 2) ? 1 : -1, (corner & 4) ? 1 : -1));
    }
  }
}

void SceneRenderer::set_camera(const CameraView& view) {
  if (!view.lookat.allFinite() || !std::isfinite(view.distance) || view.distance <= 0.0 ||
      !std::isfinite(view.azimuth_deg) || !std::isfinite(view.elevation_deg)) {
    throw std::invalid_argument("render: camera view must be finite with distance > 0");
  }
  impl_->set_camera(view);
}

const CameraView& SceneRenderer::camera() const { return impl_->view; }

Image SceneRenderer::render(const std::string& label, const std::string& caption, bool robot) {
  Impl& s = *impl_;
  s.draw(label, caption, robot);
  // OpenGL's rows run bottom-up; images top-down.
  const int W = s.options.width, H = s.options.height;
  Image img(W, H);
  const std::size_t row = 3 * static_cast<std::size_t>(W);
  for (int y = 0; y < H; ++y) {
    std::memcpy(img.rgb.data() + row * y, s.pixels.data() + row * (H - 1 - y), row);
  }
  return img;
}

}  // namespace spacehil::mujoco
