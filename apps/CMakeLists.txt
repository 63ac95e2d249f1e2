file(GLOB SPACEHIL_APP_SOURCES CONFIGURE_DEPENDS *.cpp)
add_executable(spacehil ${SPACEHIL_APP_SOURCES})
target_link_libraries(spacehil PRIVATE spacehil_validation spacehil_runtime spacehil_robot spacehil_io spacehil_core
  CLI11::CLI11 spacehil_warnings)
