# One library per layer of docs/architecture.md, in data-flow order of the HIL loop; each links
# only the layers below it. Sources are globbed per module folder, so a new file in a folder
# lands in that folder's library.
function(spacehil_sources out)
  set(_all "")
  foreach(_module ${ARGN})
    file(GLOB _files CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/spacehil/${_module}/*.cpp)
    list(APPEND _all ${_files})
  endforeach()
  set(${out} ${_all} PARENT_SCOPE)
endfunction()

# Small shared utilities: clocks, a lock-free queue, statistics. No project includes.
spacehil_sources(_util util)
add_library(spacehil_util STATIC ${_util})
target_include_directories(spacehil_util PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(spacehil_util PRIVATE spacehil_warnings)
target_compile_options(spacehil_util PRIVATE -O3)

# Core: the constant model description and the algorithms over it. It knows nothing of
# MuJoCo, files or sockets.
spacehil_sources(_core model kinematics dynamics control plant)
add_library(spacehil_core STATIC ${_core})
target_include_directories(spacehil_core PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(spacehil_core PUBLIC Eigen3::Eigen PRIVATE spacehil_warnings)
target_compile_options(spacehil_core PRIVATE -O3)

# The experiment as plain data (scenario), the robot seam and the HIL loop (runtime): still no
# MuJoCo, no files, no sockets.
spacehil_sources(_runtime scenario robot runtime)
add_library(spacehil_runtime STATIC ${_runtime})
target_link_libraries(spacehil_runtime PUBLIC spacehil_core spacehil_util Threads::Threads
  PRIVATE spacehil_warnings)
target_compile_options(spacehil_runtime PRIVATE -O3)

# File formats: scenario YAML, URDF, MJCF, HDF5 run logs, JSON. MuJoCo is linked so that every run
# log records the engine's version string and MJCF robots are read by MuJoCo's own parser (no
# spacehil/mujoco include).
spacehil_sources(_io io)
list(FILTER _io EXCLUDE REGEX "/io/mesh_file\\.cpp$")
add_library(spacehil_io STATIC ${_io})
target_include_directories(spacehil_io PUBLIC ${urdfdom_INCLUDE_DIRS} ${HDF5_INCLUDE_DIRS})
target_compile_definitions(spacehil_io PRIVATE SPACEHIL_VERSION="${PROJECT_VERSION}"
  SPACEHIL_ROBOTS_DIR="${PROJECT_SOURCE_DIR}/scenarios/robots")
target_link_libraries(spacehil_io PUBLIC spacehil_runtime nlohmann_json::nlohmann_json yaml-cpp
  ${HDF5_C_LIBRARIES} PRIVATE ${urdfdom_LIBRARIES} tinyxml mujoco::mujoco spacehil_warnings)

# Meshes MuJoCo cannot read (COLLADA), through assimp: a library of its own so that only
# rendering links assimp (and its draco, minizip), not every user of the file formats.
add_library(spacehil_mesh STATIC ${CMAKE_CURRENT_SOURCE_DIR}/spacehil/io/mesh_file.cpp)
target_link_libraries(spacehil_mesh PUBLIC spacehil_core PRIVATE assimp::assimp spacehil_warnings)

# MuJoCo adapters: MJCF from our model, the model bridge, the virtual test-bed. Rendering is
# its own library below, the only one that links OpenGL (OSMesa).
spacehil_sources(_mujoco mujoco)
list(FILTER _mujoco EXCLUDE REGEX "/mujoco/render[^/]*\\.cpp$")
add_library(spacehil_mujoco STATIC ${_mujoco})
target_link_libraries(spacehil_mujoco PUBLIC spacehil_runtime mujoco::mujoco PRIVATE spacehil_warnings)

find_package(PkgConfig REQUIRED)
pkg_check_modules(OSMESA REQUIRED IMPORTED_TARGET osmesa)
find_package(PNG REQUIRED)
file(GLOB _render CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/spacehil/mujoco/render*.cpp)
add_library(spacehil_render STATIC ${_render})
target_link_libraries(spacehil_render PUBLIC spacehil_mujoco spacehil_io spacehil_mesh
  PRIVATE PkgConfig::OSMESA PNG::PNG spacehil_warnings)

# KUKA FRI 1.15. The wire codec (our schema compiled by Debian's protoc, plus the SDK's checks)
# is a library of its own so that the fuzz targets link only it and protobuf; the client robot,
# the link and the controller emulation (the MuJoCo test-bed behind FRI) build on it.
find_package(Protobuf REQUIRED)
add_library(spacehil_fri_codec STATIC spacehil/fri/fri_1_15.proto spacehil/fri/fri_codec.cpp)
protobuf_generate(TARGET spacehil_fri_codec LANGUAGE cpp IMPORT_DIRS ${CMAKE_CURRENT_SOURCE_DIR}
  PROTOC_OUT_DIR ${CMAKE_CURRENT_BINARY_DIR})
target_include_directories(spacehil_fri_codec PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
# SYSTEM: the generated header is not ours to keep warning-free; our code including it is.
target_include_directories(spacehil_fri_codec SYSTEM PUBLIC ${CMAKE_CURRENT_BINARY_DIR})
target_link_libraries(spacehil_fri_codec PUBLIC protobuf::libprotobuf)
set_source_files_properties(spacehil/fri/fri_codec.cpp PROPERTIES
  COMPILE_OPTIONS "$<TARGET_PROPERTY:spacehil_warnings,INTERFACE_COMPILE_OPTIONS>")
target_compile_options(spacehil_fri_codec PRIVATE -O3)

spacehil_sources(_fri fri)
list(FILTER _fri EXCLUDE REGEX "/fri/fri_codec\\.cpp$")
add_library(spacehil_fri STATIC ${_fri})
target_link_libraries(spacehil_fri PUBLIC spacehil_fri_codec spacehil_mujoco spacehil_runtime
  PRIVATE spacehil_warnings)

# One experiment from a scenario: the robot it names, the loop, the HDF5 log.
spacehil_sources(_experiment experiment)
add_library(spacehil_experiment STATIC ${_experiment})
target_link_libraries(spacehil_experiment PUBLIC spacehil_fri spacehil_mujoco spacehil_io
  spacehil_runtime PRIVATE spacehil_warnings)

# Campaigns: many runs of dispersed scenarios, on a pool of threads or over MPI.
spacehil_sources(_campaign campaign)
add_library(spacehil_campaign STATIC ${_campaign})
target_link_libraries(spacehil_campaign PUBLIC spacehil_experiment spacehil_io spacehil_runtime
  PRIVATE spacehil_warnings)
if(MPI_C_FOUND)
  target_compile_definitions(spacehil_campaign PRIVATE SPACEHIL_HAVE_MPI=1)
  target_link_libraries(spacehil_campaign PRIVATE MPI::MPI_C)
endif()
target_compile_options(spacehil_campaign PRIVATE -O2)

# Post-test validation: trajectory approximation, the free-floating simulation in MuJoCo, the
# joint-torque analysis, the validation file.
spacehil_sources(_validation validation)
add_library(spacehil_validation STATIC ${_validation})
target_compile_definitions(spacehil_validation PRIVATE SPACEHIL_VERSION="${PROJECT_VERSION}")
target_link_libraries(spacehil_validation PUBLIC spacehil_mujoco spacehil_io spacehil_runtime
  PRIVATE spacehil_warnings)
target_compile_options(spacehil_validation PRIVATE -O3)

# Dynamic-parameter identification: regressor data from run logs, least squares, the physically
# consistent estimate (Ceres), excitation design.
spacehil_sources(_identification identification)
add_library(spacehil_identification STATIC ${_identification})
target_link_libraries(spacehil_identification PUBLIC spacehil_validation spacehil_io spacehil_runtime
  PRIVATE Ceres::ceres spacehil_warnings)
target_compile_options(spacehil_identification PRIVATE -O3)
