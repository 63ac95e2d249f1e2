# Core: the constant model description and the algorithms over it. It knows nothing of
# MuJoCo, files or sockets (module order = data flow of the HIL loop).
file(GLOB_RECURSE SPACEHIL_CORE_SOURCES CONFIGURE_DEPENDS
  spacehil/model/*.cpp spacehil/kinematics/*.cpp spacehil/dynamics/*.cpp)
add_library(spacehil_core STATIC ${SPACEHIL_CORE_SOURCES})
target_include_directories(spacehil_core PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(spacehil_core PUBLIC Eigen3::Eigen PRIVATE spacehil_warnings)
target_compile_options(spacehil_core PRIVATE -O3)

# I/O: URDF import, MJCF export, the MuJoCo bridge, JSON.
file(GLOB_RECURSE SPACEHIL_IO_SOURCES CONFIGURE_DEPENDS spacehil/io/*.cpp)
add_library(spacehil_io STATIC ${SPACEHIL_IO_SOURCES})
target_include_directories(spacehil_io PUBLIC ${CMAKE_CURRENT_SOURCE_DIR} ${urdfdom_INCLUDE_DIRS})
target_link_libraries(spacehil_io PUBLIC spacehil_core mujoco::mujoco nlohmann_json::nlohmann_json
  PRIVATE ${urdfdom_LIBRARIES} spacehil_warnings)
