# Core: the constant model description and the algorithms over it. It knows nothing of
# MuJoCo, files or sockets (module order = data flow of the HIL loop).
file(GLOB_RECURSE SPACEHIL_CORE_SOURCES CONFIGURE_DEPENDS
  spacehil/model/*.cpp spacehil/kinematics/*.cpp spacehil/dynamics/*.cpp
  spacehil/control/*.cpp spacehil/plant/*.cpp)
add_library(spacehil_core STATIC ${SPACEHIL_CORE_SOURCES})
target_include_directories(spacehil_core PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(spacehil_core PUBLIC Eigen3::Eigen PRIVATE spacehil_warnings)
target_compile_options(spacehil_core PRIVATE -O3)

# I/O: URDF import, MJCF export, the MuJoCo bridge, JSON, YAML scenarios, HDF5 logs.
file(GLOB_RECURSE SPACEHIL_IO_SOURCES CONFIGURE_DEPENDS spacehil/io/*.cpp)
list(FILTER SPACEHIL_IO_SOURCES EXCLUDE REGEX "/io/fri/")
list(FILTER SPACEHIL_IO_SOURCES EXCLUDE REGEX "/io/render\\.cpp$")
add_library(spacehil_io STATIC ${SPACEHIL_IO_SOURCES})
target_include_directories(spacehil_io PUBLIC ${CMAKE_CURRENT_SOURCE_DIR} ${urdfdom_INCLUDE_DIRS}
  ${HDF5_INCLUDE_DIRS})
target_compile_definitions(spacehil_io PRIVATE SPACEHIL_VERSION="${PROJECT_VERSION}")
target_link_libraries(spacehil_io PUBLIC spacehil_core mujoco::mujoco nlohmann_json::nlohmann_json
  yaml-cpp Threads::Threads ${HDF5_C_LIBRARIES}
  PRIVATE ${urdfdom_LIBRARIES} spacehil_warnings)

# KUKA FRI 1.15 wire codec: our schema compiled by Debian's protoc, plus the SDK's checks.
# Apart from the rest of io so that the fuzz targets link only this and protobuf.
find_package(Protobuf REQUIRED)
add_library(spacehil_fri STATIC spacehil/io/fri/fri_1_15.proto spacehil/io/fri/fri_codec.cpp)
protobuf_generate(TARGET spacehil_fri LANGUAGE cpp IMPORT_DIRS ${CMAKE_CURRENT_SOURCE_DIR}
  PROTOC_OUT_DIR ${CMAKE_CURRENT_BINARY_DIR})
target_include_directories(spacehil_fri PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
# SYSTEM: the generated header is not ours to keep warning-free; our code including it is.
target_include_directories(spacehil_fri SYSTEM PUBLIC ${CMAKE_CURRENT_BINARY_DIR})
target_link_libraries(spacehil_fri PUBLIC protobuf::libprotobuf)
set_source_files_properties(spacehil/io/fri/fri_codec.cpp PROPERTIES
  COMPILE_OPTIONS "$<TARGET_PROPERTY:spacehil_warnings,INTERFACE_COMPILE_OPTIONS>")
target_compile_options(spacehil_fri PRIVATE -O3)

# Offscreen rendering (figure 7, videos): MuJoCo's renderer in a Mesa OSMesa software context,
# PNG by libpng. Apart from io so that only what renders links OpenGL.
find_package(PkgConfig REQUIRED)
pkg_check_modules(OSMESA REQUIRED IMPORTED_TARGET osmesa)
find_package(PNG REQUIRED)
add_library(spacehil_render STATIC spacehil/io/render.cpp)
target_link_libraries(spacehil_render PUBLIC spacehil_io spacehil_core
  PRIVATE PkgConfig::OSMESA PNG::PNG spacehil_warnings)

# Robots: the interface, the ideal robot, the MuJoCo virtual test-bed, the test-bed as an FRI
# robot controller.
file(GLOB_RECURSE SPACEHIL_ROBOT_SOURCES CONFIGURE_DEPENDS spacehil/robot/*.cpp)
add_library(spacehil_robot STATIC ${SPACEHIL_ROBOT_SOURCES})
target_link_libraries(spacehil_robot PUBLIC spacehil_io spacehil_fri spacehil_core PRIVATE spacehil_warnings)

# Runtime: scenario defaults, the HIL loop, clocks.
file(GLOB_RECURSE SPACEHIL_RUNTIME_SOURCES CONFIGURE_DEPENDS spacehil/runtime/*.cpp)
add_library(spacehil_runtime STATIC ${SPACEHIL_RUNTIME_SOURCES})
target_link_libraries(spacehil_runtime PUBLIC spacehil_robot spacehil_io spacehil_core
  PRIVATE spacehil_warnings)

# Validation (post-test, issue 4): trajectory approximation, the free-floating inverse-dynamics
# simulation in MuJoCo, the joint-torque analysis, the validation file.
file(GLOB_RECURSE SPACEHIL_VALIDATION_SOURCES CONFIGURE_DEPENDS spacehil/validation/*.cpp)
add_library(spacehil_validation STATIC ${SPACEHIL_VALIDATION_SOURCES})
target_compile_definitions(spacehil_validation PRIVATE SPACEHIL_VERSION="${PROJECT_VERSION}")
target_link_libraries(spacehil_validation PUBLIC spacehil_runtime spacehil_robot spacehil_io spacehil_core
  PRIVATE spacehil_warnings)
target_compile_options(spacehil_validation PRIVATE -O3)
