find_package(GTest REQUIRED)
include(GoogleTest)

# The helpers every test executable shares, compiled once. The allocation counter interposes
# malloc, so it is an object library: linked into each executable, not picked from an archive.
add_library(spacehil_test_support STATIC support/test_support.cpp support/cli.cpp
  support/fri_samples.cpp support/fri_fake.cpp support/planar_arm.cpp support/logged_run.cpp)
target_include_directories(spacehil_test_support PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(spacehil_test_support PUBLIC spacehil_experiment spacehil_validation
  spacehil_identification GTest::gtest)
target_compile_definitions(spacehil_test_support PUBLIC
  SPACEHIL_TEST_DATA_DIR="${PROJECT_SOURCE_DIR}/tests/data"
  SPACEHIL_CLI="$<TARGET_FILE:spacehil>")
add_library(spacehil_allocation_counter OBJECT support/allocation_counter.cpp)
target_include_directories(spacehil_allocation_counter PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})

# One test executable per module; files are picked up from tests/<module>/.
foreach(module util model kinematics dynamics control plant scenario robot runtime io mujoco fri experiment validation identification campaign render apps)
  file(GLOB _sources CONFIGURE_DEPENDS ${module}/*.cpp)
  if(_sources)
    add_executable(test_${module} ${_sources} $<TARGET_OBJECTS:spacehil_allocation_counter>)
    target_link_libraries(test_${module} PRIVATE spacehil_test_support GTest::gtest_main)
    add_dependencies(test_${module} spacehil)
    gtest_discover_tests(test_${module} DISCOVERY_TIMEOUT 60)
  endif()
endforeach()
if(TARGET test_campaign)
  target_link_libraries(test_campaign PRIVATE spacehil_campaign)
endif()
# Only the rendering tests link OpenGL (OSMesa), through spacehil_render.
if(TARGET test_render)
  target_link_libraries(test_render PRIVATE spacehil_render)
endif()

# The report (python/spacehil_report) runs on Debian's interpreter, which has numpy, scipy,
# matplotlib and h5py from apt (scripts/install-deps); the test makes a short real run with the
# spacehil binary built here.
set(SPACEHIL_PYTHON /usr/bin/python3 CACHE FILEPATH "Python with numpy, scipy, matplotlib, h5py")
add_test(NAME report.python COMMAND ${SPACEHIL_PYTHON} -m unittest -v test_report
  WORKING_DIRECTORY ${CMAKE_CURRENT_SOURCE_DIR}/report)
set_tests_properties(report.python PROPERTIES TIMEOUT 300
  ENVIRONMENT "PYTHONPATH=${PROJECT_SOURCE_DIR}/python;PYTHONDONTWRITEBYTECODE=1;SPACEHIL_CLI=$<TARGET_FILE:spacehil>;SPACEHIL_PYTHON=${SPACEHIL_PYTHON};MPLCONFIGDIR=${CMAKE_CURRENT_BINARY_DIR}/mplconfig")
# Every end effector of a multi-arm run (scenarios/two_arm_servicer.yaml): the log against the
# URDF's own forward kinematics (numpy), validation and report per end effector.
add_test(NAME report.end_effectors COMMAND ${SPACEHIL_PYTHON} -m unittest -v test_end_effectors
  WORKING_DIRECTORY ${CMAKE_CURRENT_SOURCE_DIR}/report)
set_tests_properties(report.end_effectors PROPERTIES TIMEOUT 300
  ENVIRONMENT "PYTHONPATH=${PROJECT_SOURCE_DIR}/python;PYTHONDONTWRITEBYTECODE=1;SPACEHIL_CLI=$<TARGET_FILE:spacehil>;MPLCONFIGDIR=${CMAKE_CURRENT_BINARY_DIR}/mplconfig")
add_test(NAME report.campaign COMMAND ${SPACEHIL_PYTHON} -m unittest -v test_campaign_report
  WORKING_DIRECTORY ${CMAKE_CURRENT_SOURCE_DIR}/report)
set_tests_properties(report.campaign PROPERTIES TIMEOUT 120
  ENVIRONMENT "PYTHONPATH=${PROJECT_SOURCE_DIR}/python;PYTHONDONTWRITEBYTECODE=1;SPACEHIL_CLI=$<TARGET_FILE:spacehil>;MPLCONFIGDIR=${CMAKE_CURRENT_BINARY_DIR}/mplconfig")

# The architecture's one rule (docs/architecture.md): every include points down the data flow.
add_test(NAME repo.layers COMMAND ${SPACEHIL_PYTHON} ${PROJECT_SOURCE_DIR}/scripts/check-layers)

# No tracked file may name a folder of one particular machine (scripts/check-no-machine-paths).
add_test(NAME repo.no_machine_paths COMMAND ${PROJECT_SOURCE_DIR}/scripts/check-no-machine-paths
  WORKING_DIRECTORY ${PROJECT_SOURCE_DIR})
set_tests_properties(repo.no_machine_paths PROPERTIES SKIP_RETURN_CODE 77)

# scripts/soak-test refuses a soak too short to judge memory before it runs anything (it used to
# run it and then fail its verdict).
add_test(NAME repo.soak_test_too_short
  COMMAND ${SPACEHIL_PYTHON} ${PROJECT_SOURCE_DIR}/scripts/soak-test --duration 30 --port 30540
          --build ${CMAKE_BINARY_DIR} --out ${CMAKE_CURRENT_BINARY_DIR}/soak_too_short)
set_tests_properties(repo.soak_test_too_short PROPERTIES TIMEOUT 20
  PASS_REGULAR_EXPRESSION "--duration 30 s is too short: .* give at least 70 s")

# The shipped FRI example (README, docs/fri_testbed.md): the test-bed in TORQUE mode with a
# requested frame, our FRI client running scenarios/fri_torque.yaml against it over loopback.
add_test(NAME example.fri_torque_loopback
  COMMAND sh ${PROJECT_SOURCE_DIR}/scenarios/fri_torque_loopback.sh $<TARGET_FILE:spacehil>
          ${CMAKE_CURRENT_BINARY_DIR}/example_fri_torque)
set_tests_properties(example.fri_torque_loopback PROPERTIES TIMEOUT 60 RUN_SERIAL TRUE)
# A controller that numbers its axes from the flange (scenarios/fri_joint_map.yaml,
# controller_joint_order): the test-bed plays it, our FRI client runs it over loopback.
add_test(NAME example.fri_joint_map_loopback
  COMMAND sh ${PROJECT_SOURCE_DIR}/scenarios/fri_joint_map_loopback.sh $<TARGET_FILE:spacehil>
          ${CMAKE_CURRENT_BINARY_DIR}/example_fri_joint_map)
set_tests_properties(example.fri_joint_map_loopback PROPERTIES TIMEOUT 60 RUN_SERIAL TRUE)

# Python bindings (python/, `import spacehil`): pytest against the CLI built here, and the
# shipped example (a model, the paper's run, a figure).
if(TARGET spacehil_python)
  set(_pyenv "PYTHONPATH=${CMAKE_BINARY_DIR}/python;PYTHONDONTWRITEBYTECODE=1;SPACEHIL_CLI=$<TARGET_FILE:spacehil>;SPACEHIL_SOURCE_DIR=${PROJECT_SOURCE_DIR};MPLCONFIGDIR=${CMAKE_CURRENT_BINARY_DIR}/mplconfig")
  add_test(NAME python.bindings
    COMMAND ${SPACEHIL_PYTHON} -m pytest -q -p no:cacheprovider --basetemp=${CMAKE_CURRENT_BINARY_DIR}/pytest_tmp
            ${CMAKE_CURRENT_SOURCE_DIR}/python)
  set_tests_properties(python.bindings PROPERTIES TIMEOUT 300 ENVIRONMENT "${_pyenv}")
  add_test(NAME example.python_quickstart
    COMMAND ${SPACEHIL_PYTHON} ${PROJECT_SOURCE_DIR}/examples/python_quickstart.py
            --out ${CMAKE_CURRENT_BINARY_DIR}/python_quickstart)
  set_tests_properties(example.python_quickstart PROPERTIES TIMEOUT 120 ENVIRONMENT "${_pyenv}")
endif()
# The shipped identification example (README, docs/identification.md): excite the test-bed's
# changed iiwa, identify it from the paper's prior, predict a second trajectory's torques.
add_test(NAME example.identification
  COMMAND sh ${PROJECT_SOURCE_DIR}/scenarios/identification_example.sh $<TARGET_FILE:spacehil>
          ${CMAKE_CURRENT_BINARY_DIR}/example_identification)
set_tests_properties(example.identification PROPERTIES TIMEOUT 120
  ENVIRONMENT "MPLCONFIGDIR=${CMAKE_CURRENT_BINARY_DIR}/mplconfig")
# The microgravity-emulation examples (docs/emulation.md): the free-floating arm on the ideal
# robot, the contact mock-up on the MuJoCo test-bed with no delay and with 25 ms naive and
# stabilised, a safety stop; the figure from the contact logs.
foreach(_emu free_floating contact_mockup contact_delay25_naive contact_delay25_passivity
        identified_compensation identified_compensation_rest contact_wrist_wrench
        contact_delay25_predictor contact_moving contact_friction contact_reactive)
  add_test(NAME example.emulation_${_emu}
    COMMAND $<TARGET_FILE:spacehil> run ${PROJECT_SOURCE_DIR}/scenarios/emulation/${_emu}.yaml
            --quiet --out ${CMAKE_CURRENT_BINARY_DIR}/example_emulation)
  set_tests_properties(example.emulation_${_emu} PROPERTIES TIMEOUT 60
    PASS_REGULAR_EXPRESSION "status +completed" FIXTURES_SETUP emulation_logs)
endforeach()
# Emulation over FRI (docs/emulation.md "The real robot's side"): the test-bed plays the contact
# scenario in TORQUE mode, our client emulates against it over loopback with FRI's external torque.
add_test(NAME example.emulation_fri_loopback
  COMMAND sh ${PROJECT_SOURCE_DIR}/scenarios/emulation/fri_loopback.sh $<TARGET_FILE:spacehil>
          ${CMAKE_CURRENT_BINARY_DIR}/example_emulation_fri)
set_tests_properties(example.emulation_fri_loopback PROPERTIES TIMEOUT 60 RUN_SERIAL TRUE)
add_test(NAME example.emulation_velocity_stop
  COMMAND $<TARGET_FILE:spacehil> run ${PROJECT_SOURCE_DIR}/scenarios/emulation/velocity_stop.yaml
          --quiet --out ${CMAKE_CURRENT_BINARY_DIR}/example_emulation)
set_tests_properties(example.emulation_velocity_stop PROPERTIES TIMEOUT 60
  PASS_REGULAR_EXPRESSION "emulation safety stop: .*joint 6 would move at .*robot stopped")
# The gravity-compensation quality of the identified-model example (docs/emulation.md): the
# model in use leaves the sensor noise, the paper's model of the emulated arm does not.
add_test(NAME example.emulation_compensation
  COMMAND $<TARGET_FILE:spacehil> compensation
          ${CMAKE_CURRENT_BINARY_DIR}/example_emulation/emulation_identified_compensation_rest.h5
          ${CMAKE_CURRENT_BINARY_DIR}/example_emulation/emulation_identified_compensation.h5
          --out ${CMAKE_CURRENT_BINARY_DIR}/example_emulation/compensation)
set_tests_properties(example.emulation_compensation PROPERTIES TIMEOUT 60 FIXTURES_REQUIRED emulation_logs
  ENVIRONMENT "MPLCONFIGDIR=${CMAKE_CURRENT_BINARY_DIR}/mplconfig"
  PASS_REGULAR_EXPRESSION "figure: .*compensation.png"
  FAIL_REGULAR_EXPRESSION "\n/[^\n]*compensation[.]png")  # the path once, not also Python's bare line
add_test(NAME report.emulation
  COMMAND ${SPACEHIL_PYTHON} -m spacehil_report.emulation
          ${CMAKE_CURRENT_BINARY_DIR}/example_emulation/emulation_contact_mockup.h5
          ${CMAKE_CURRENT_BINARY_DIR}/example_emulation/emulation_contact_delay25_naive.h5
          ${CMAKE_CURRENT_BINARY_DIR}/example_emulation/emulation_contact_delay25_passivity.h5
          --out ${CMAKE_CURRENT_BINARY_DIR}/example_emulation/figures)
set_tests_properties(report.emulation PROPERTIES TIMEOUT 60 FIXTURES_REQUIRED emulation_logs
  ENVIRONMENT "PYTHONPATH=${PROJECT_SOURCE_DIR}/python;PYTHONDONTWRITEBYTECODE=1;MPLCONFIGDIR=${CMAKE_CURRENT_BINARY_DIR}/mplconfig")
# Validation of the contact examples against the pure simulation in microgravity
# (docs/emulation.md "Validating an emulation run"), and their figure.
set(_emu_validated contact_mockup contact_delay25_naive contact_delay25_passivity
    contact_delay25_predictor contact_moving contact_friction contact_wrist_wrench contact_reactive)
foreach(_emu IN LISTS _emu_validated)
  add_test(NAME example.emulation_validate_${_emu}
    COMMAND $<TARGET_FILE:spacehil> validate ${CMAKE_CURRENT_BINARY_DIR}/example_emulation/emulation_${_emu}.h5)
  set_tests_properties(example.emulation_validate_${_emu} PROPERTIES TIMEOUT 60
    FIXTURES_REQUIRED emulation_logs FIXTURES_SETUP emulation_validations
    PASS_REGULAR_EXPRESSION "emulation - pure simulation in microgravity \\(with the mock-up's contact\\)")
endforeach()
# Two figures of docs/emulation.md: the delay schemes, and the other contacts.
foreach(_fig IN ITEMS "delay:contact_mockup contact_delay25_naive contact_delay25_passivity contact_delay25_predictor"
                      "contacts:contact_mockup contact_moving contact_reactive contact_friction contact_wrist_wrench")
  string(REGEX REPLACE ":.*" "" _name "${_fig}")
  string(REGEX REPLACE "^[a-z]*:" "" _runs "${_fig}")
  string(REPLACE " " ";" _runs "${_runs}")
  set(_files)
  foreach(_emu IN LISTS _runs)
    list(APPEND _files ${CMAKE_CURRENT_BINARY_DIR}/example_emulation/emulation_${_emu}.validation.h5)
  endforeach()
  add_test(NAME report.emulation_reference_${_name}
    COMMAND ${SPACEHIL_PYTHON} -m spacehil_report.emulation --reference ${_files}
            --out ${CMAKE_CURRENT_BINARY_DIR}/example_emulation/figures_reference_${_name})
  set_tests_properties(report.emulation_reference_${_name} PROPERTIES TIMEOUT 60
    FIXTURES_REQUIRED emulation_validations PASS_REGULAR_EXPRESSION "emulation_reference.png"
    ENVIRONMENT "PYTHONPATH=${PROJECT_SOURCE_DIR}/python;PYTHONDONTWRITEBYTECODE=1;MPLCONFIGDIR=${CMAKE_CURRENT_BINARY_DIR}/mplconfig")
endforeach()

# The shipped COLLADA example (README, `spacehil render`): the arm of scenarios/file_arm.yaml is
# drawn by the .dae meshes of scenarios/robots/arm6_meshes/ (render fails if it cannot read them).
add_test(NAME example.render_file_arm
  COMMAND sh -c "\"$0\" run \"$1\" --duration 1 --quiet --out \"$2\" && \"$0\" render \"$2/file_arm.h5\" --out \"$2/frames\" --times 0,1 --width 320 --height 240 --quiet"
          $<TARGET_FILE:spacehil> ${PROJECT_SOURCE_DIR}/scenarios/file_arm.yaml
          ${CMAKE_CURRENT_BINARY_DIR}/example_render_file_arm)
set_tests_properties(example.render_file_arm PROPERTIES TIMEOUT 60
  PASS_REGULAR_EXPRESSION "frames/fig07.png")

# The capture examples (docs/capture.md): one on the MuJoCo test-bed through the CLI, and the
# campaign over spin rates (the ideal-robot examples run in tests/runtime/test_capture.cpp).
add_test(NAME example.capture_mujoco
  COMMAND $<TARGET_FILE:spacehil> run ${PROJECT_SOURCE_DIR}/scenarios/capture/major_axis_spin_mujoco.yaml
          --quiet --out ${CMAKE_CURRENT_BINARY_DIR}/example_capture)
set_tests_properties(example.capture_mujoco PROPERTIES TIMEOUT 60
  PASS_REGULAR_EXPRESSION "capture +success, ended in done" FIXTURES_SETUP capture_log)
# The capture figure from that log (python/spacehil_report/capture.py).
add_test(NAME report.capture
  COMMAND ${SPACEHIL_PYTHON} -m spacehil_report.capture
          ${CMAKE_CURRENT_BINARY_DIR}/example_capture/capture_major_axis_spin_mujoco.h5
          --out ${CMAKE_CURRENT_BINARY_DIR}/example_capture/figures)
set_tests_properties(report.capture PROPERTIES TIMEOUT 60 FIXTURES_REQUIRED capture_log
  ENVIRONMENT "PYTHONPATH=${PROJECT_SOURCE_DIR}/python;PYTHONDONTWRITEBYTECODE=1;MPLCONFIGDIR=${CMAKE_CURRENT_BINARY_DIR}/mplconfig")
# (a fresh directory each time: a campaign refuses to overwrite results without --resume)
add_test(NAME example.capture_campaign
  COMMAND sh -c "rm -rf \"$1\" && \"$0\" campaign \"$2\" --out \"$1\""
          $<TARGET_FILE:spacehil> ${CMAKE_CURRENT_BINARY_DIR}/example_capture_campaign
          ${PROJECT_SOURCE_DIR}/scenarios/campaigns/capture_spin_rates.yaml)
set_tests_properties(example.capture_campaign PROPERTIES TIMEOUT 120
  PASS_REGULAR_EXPRESSION "capture_success")
