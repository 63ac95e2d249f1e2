find_package(GTest REQUIRED)
include(GoogleTest)

# One test executable per module; files are picked up from tests/<module>/.
foreach(module model kinematics dynamics control plant robot runtime io apps)
  file(GLOB _sources CONFIGURE_DEPENDS ${module}/*.cpp)
  if(_sources)
    add_executable(test_${module} ${_sources} support/test_support.cpp support/allocation_counter.cpp
      support/cli.cpp support/fri_samples.cpp support/fri_fake.cpp)
    target_include_directories(test_${module} PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
    target_link_libraries(test_${module} PRIVATE spacehil_runtime spacehil_robot spacehil_io spacehil_fri spacehil_core
      GTest::gtest_main GTest::gtest)
    target_compile_definitions(test_${module} PRIVATE
      SPACEHIL_SHARED_DIR="${SPACEHIL_SHARED_DIR}"
      SPACEHIL_CLI="$<TARGET_FILE:spacehil>")
    add_dependencies(test_${module} spacehil)
    gtest_discover_tests(test_${module} DISCOVERY_TIMEOUT 60)
  endif()
endforeach()
