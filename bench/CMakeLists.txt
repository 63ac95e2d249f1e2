find_package(benchmark REQUIRED)
file(GLOB SPACEHIL_BENCH_SOURCES CONFIGURE_DEPENDS *.cpp)
if(SPACEHIL_BENCH_SOURCES)
  add_executable(spacehil_bench ${SPACEHIL_BENCH_SOURCES})
  target_link_libraries(spacehil_bench PRIVATE spacehil_io spacehil_core benchmark::benchmark)
  target_compile_options(spacehil_bench PRIVATE -O3)
endif()

# Offscreen rendering apart, so that spacehil_bench does not link OpenGL.
add_executable(spacehil_render_bench render/bench_render.cpp)
target_link_libraries(spacehil_render_bench PRIVATE spacehil_render spacehil_io spacehil_core
  benchmark::benchmark spacehil_warnings)
