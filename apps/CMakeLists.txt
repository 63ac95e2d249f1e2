file(GLOB SPACEHIL_APP_SOURCES CONFIGURE_DEPENDS *.cpp)
add_executable(spacehil ${SPACEHIL_APP_SOURCES})
target_link_libraries(spacehil PRIVATE spacehil_campaign spacehil_experiment spacehil_validation spacehil_identification spacehil_render
  CLI11::CLI11 spacehil_warnings)
target_compile_definitions(spacehil PRIVATE SPACEHIL_PYTHON_SOURCE_DIR="${PROJECT_SOURCE_DIR}/python")
