find_package(benchmark REQUIRED)
file(GLOB SPACEHIL_BENCH_SOURCES CONFIGURE_DEPENDS *.cpp)
if(SPACEHIL_BENCH_SOURCES)
  # fri_samples: the test messages of the FRI codec (bench_fri.cpp).
  add_executable(spacehil_bench ${SPACEHIL_BENCH_SOURCES} ${PROJECT_SOURCE_DIR}/tests/support/fri_samples.cpp)
  target_include_directories(spacehil_bench PRIVATE ${PROJECT_SOURCE_DIR}/tests)
  target_link_libraries(spacehil_bench PRIVATE spacehil_identification spacehil_campaign spacehil_mujoco spacehil_io spacehil_fri_codec spacehil_runtime benchmark::benchmark)
  target_compile_definitions(spacehil_bench PRIVATE SPACEHIL_SCENARIO_DIR="${PROJECT_SOURCE_DIR}/scenarios")
  target_compile_options(spacehil_bench PRIVATE -O3)
  target_compile_definitions(spacehil_bench PRIVATE SPACEHIL_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
endif()

# Offscreen rendering apart, so that spacehil_bench does not link OpenGL.
add_executable(spacehil_render_bench render/bench_render.cpp)
target_link_libraries(spacehil_render_bench PRIVATE spacehil_render
  benchmark::benchmark spacehil_warnings)
target_compile_definitions(spacehil_render_bench PRIVATE SPACEHIL_SCENARIO_DIR="${PROJECT_SOURCE_DIR}/scenarios")
