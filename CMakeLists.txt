cmake_minimum_required(VERSION 3.25)
project(spacehil VERSION 0.1.0 LANGUAGES C CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE Release)
endif()

option(SPACEHIL_BUILD_TESTS "Build the tests" ON)

# Instruction set: x86-64-v3 (AVX2 + FMA) when the build machine runs it, which cuts the core's
# instruction count by about a quarter (bench/, docs/performance.md). Applied to every target
# alike, so that all translation units agree on Eigen's alignment. v3 rather than native keeps
# valgrind (no AVX-512) usable for instruction counts.
include(CheckCXXSourceRuns)
set(CMAKE_REQUIRED_FLAGS "-march=x86-64-v3")
check_cxx_source_runs("int main() { __builtin_cpu_init(); return (__builtin_cpu_supports(\"avx2\") && __builtin_cpu_supports(\"fma\")) ? 0 : 1; }" SPACEHIL_HOST_HAS_X86_64_V3)
unset(CMAKE_REQUIRED_FLAGS)
if(SPACEHIL_HOST_HAS_X86_64_V3)
  set(_arch_default "-march=x86-64-v3")
else()
  set(_arch_default "")
endif()
set(SPACEHIL_ARCH_FLAGS "${_arch_default}" CACHE STRING "Instruction-set flags for every target")
separate_arguments(_arch_flags UNIX_COMMAND "${SPACEHIL_ARCH_FLAGS}")
add_compile_options(${_arch_flags})
option(SPACEHIL_BUILD_BENCH "Build the benchmarks" ON)

find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(mujoco REQUIRED)
find_package(urdfdom REQUIRED)
find_package(CLI11 REQUIRED)
find_package(nlohmann_json 3 REQUIRED)
find_package(yaml-cpp REQUIRED)
find_package(HDF5 REQUIRED COMPONENTS C)
# COLLADA (.dae) meshes of URDF visuals for `spacehil render` (Debian ships assimp's config).
find_package(assimp 5 CONFIG REQUIRED)
find_package(Threads REQUIRED)
# Physically consistent parameter identification (nonlinear least squares).
find_package(Ceres REQUIRED)
# Campaigns on a cluster (`mpirun ... spacehil campaign --mpi`); without it campaigns run locally.
find_package(MPI COMPONENTS C)

# Warnings everywhere in our own code; the core must stay clean.
add_library(spacehil_warnings INTERFACE)
target_compile_options(spacehil_warnings INTERFACE -Wall -Wextra -Wpedantic -Wshadow -Wconversion
  -Wno-sign-conversion)

# Python bindings (`import spacehil`, python/) link the core's static libraries into a shared
# module, so every library is position-independent. -fno-semantic-interposition keeps what PIC
# would otherwise cost the executables (calls within a library bound, inlined, as without PIC).
option(SPACEHIL_BUILD_PYTHON "Build the Python bindings" ON)
if(SPACEHIL_BUILD_PYTHON)
  set(CMAKE_POSITION_INDEPENDENT_CODE ON)
  add_compile_options(-fno-semantic-interposition)
endif()

add_subdirectory(src)
add_subdirectory(apps)
if(SPACEHIL_BUILD_PYTHON)
  add_subdirectory(python)
endif()
if(SPACEHIL_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
  add_subdirectory(fuzz)
endif()
if(SPACEHIL_BUILD_BENCH)
  add_subdirectory(bench)
endif()
