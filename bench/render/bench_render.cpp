// Per-frame cost of the offscreen renderer (Mesa's software OpenGL through OSMesa): the test-bed
// and satellite scenes at 640x480 with the settings `spacehil render` uses, and what shadows,
// multisampling and size cost. Wall-clock time (UseRealTime): Mesa's llvmpipe rasterises on
// worker threads, so the calling thread's CPU time would under-count.
#include <benchmark/benchmark.h>
#include <unistd.h>

#include <cstdio>
#include <filesystem>
#include <string>

#include "spacehil/io/mesh_file.hpp"
#include "spacehil/io/urdf.hpp"
#include "spacehil/model/builtin.hpp"
#include "spacehil/mujoco/mjcf.hpp"
#include "spacehil/mujoco/mujoco_model.hpp"
#include "spacehil/mujoco/render.hpp"

namespace {

using namespace spacehil;

VectorJ config(int k) {
  VectorJ th = builtin::paper_scenario().theta_initial;
  th[1] -= 0.01 * (k % 50);  // a moving arm: each frame differs, as in a video
  th[3] += 0.01 * (k % 50);
  return th;
}

mujoco::RenderOptions options(int width, int height, bool shadows, bool reflections, int samples) {
  mujoco::RenderOptions o;
  o.width = width;
  o.height = height;
  o.shadows = shadows;
  o.reflections = reflections;
  o.samples = samples;
  return o;
}

// args: width, height, shadows (0/1), floor reflection (0/1), multisamples
void BM_RenderTestbed(benchmark::State& state) {
  FixedBaseModel m;
  m.arm = builtin::iiwa14_paper();
  mujoco::SceneRenderer r(m, options(int(state.range(0)), int(state.range(1)), state.range(2) != 0,
                                 state.range(3) != 0, int(state.range(4))));
  std::vector<Vector3d> pts;
  r.set_configuration(config(0));
  r.append_bounds(pts);
  r.set_camera(mujoco::fit_camera(pts, mujoco::default_view(mujoco::SceneKind::Testbed), 45.0,
                              double(state.range(0)) / double(state.range(1))));
  int k = 0;
  for (auto _ : state) {
    r.set_configuration(config(k++));
    mujoco::Image img = r.render("t = 1.00 s", "virtual test-bed: measured joints");
    benchmark::DoNotOptimize(img.rgb.data());
  }
}
BENCHMARK(BM_RenderTestbed)
    ->ArgNames({"w", "h", "shadows", "reflect", "msaa"})
    ->Args({640, 480, 1, 1, 4})  // spacehil render's settings
    ->Args({640, 480, 0, 1, 4})
    ->Args({640, 480, 1, 0, 4})
    ->Args({640, 480, 0, 0, 4})
    ->Args({640, 480, 1, 1, 0})
    ->Args({640, 480, 0, 0, 0})
    ->Args({320, 240, 1, 1, 4})
    ->Args({160, 120, 1, 1, 4})
    ->Args({160, 120, 0, 0, 4})
    ->Args({160, 120, 1, 1, 0})
    ->Args({160, 120, 0, 0, 0})
    ->Args({1280, 960, 1, 1, 4})
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime();

void BM_RenderSatellite(benchmark::State& state) {
  mujoco::SceneRenderer r(builtin::paper_system(), options(640, 480, true, true, 4));
  std::vector<Vector3d> pts;
  r.set_configuration(SatellitePose{}, config(0));
  r.append_bounds(pts);
  r.set_camera(
      mujoco::fit_camera(pts, mujoco::default_view(mujoco::SceneKind::Satellite), 45.0, 640.0 / 480.0));
  r.set_ghost(SatellitePose{});
  int k = 0;
  for (auto _ : state) {
    SatellitePose p;
    p.r_s_ine.x() = 0.001 * (k % 50);
    r.set_configuration(p, config(k++));
    mujoco::Image img = r.render("t = 1.00 s");
    benchmark::DoNotOptimize(img.rgb.data());
  }
}
BENCHMARK(BM_RenderSatellite)->Unit(benchmark::kMillisecond)->UseRealTime();

void BM_WritePng640x480(benchmark::State& state) {
  FixedBaseModel m;
  m.arm = builtin::iiwa14_paper();
  mujoco::SceneRenderer r(m, options(640, 480, true, true, 4));
  std::vector<Vector3d> pts;
  r.set_configuration(config(0));
  r.append_bounds(pts);
  r.set_camera(mujoco::fit_camera(pts, mujoco::default_view(mujoco::SceneKind::Testbed), 45.0, 640.0 / 480.0));
  const mujoco::Image img = r.render("t = 1.00 s");
  const std::string path = (std::filesystem::temp_directory_path() /
                            ("spacehil_bench_render_" + std::to_string(::getpid()) + ".png"))
                               .string();
  for (auto _ : state) mujoco::write_png(path, img);
  std::remove(path.c_str());
}
BENCHMARK(BM_WritePng640x480)->Unit(benchmark::kMillisecond)->UseRealTime();

// COLLADA meshes (scenarios/robots/arm6_meshes, the example's): reading one file with assimp.
void BM_ReadColladaMesh(benchmark::State& state) {
  const std::string file = std::string(SPACEHIL_SCENARIO_DIR) + "/robots/arm6_meshes/" +
                           (state.range(0) == 0 ? "link.dae" : "base.dae");
  for (auto _ : state) benchmark::DoNotOptimize(io::read_collada_mesh(file).triangles.size());
}
BENCHMARK(BM_ReadColladaMesh)->ArgName("base")->Arg(0)->Arg(1)->Unit(benchmark::kMicrosecond);

// The render model of arm6.urdf as a scene's set-up pays it: MJCF text and MuJoCo's compile,
// with its 7 COLLADA visuals (arg 1) and with capsules (arg 0), for the same-run ratio.
void BM_RenderModelArm6(benchmark::State& state) {
  FixedBaseModel m;
  m.arm = io::arm_from_urdf_file(std::string(SPACEHIL_SCENARIO_DIR) + "/robots/arm6.urdf",
                                 "base_link", "link_ee");
  m.arm.visual_dir = std::string(SPACEHIL_SCENARIO_DIR) + "/robots";
  if (state.range(0) == 0) m.arm.visuals.clear();
  mujoco::MjcfOptions o;
  o.file_shapes = true;
  o.motors = false;
  o.read_collada = io::read_collada_mesh;
  for (auto _ : state) {
    mujoco::MujocoModel mj(mujoco::mjcf_from_model(m, o));
    benchmark::DoNotOptimize(mj.model());
  }
}
BENCHMARK(BM_RenderModelArm6)->ArgName("collada")->Arg(0)->Arg(1)->Unit(benchmark::kMillisecond);

}  // namespace

BENCHMARK_MAIN();
