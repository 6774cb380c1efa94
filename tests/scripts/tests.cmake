# Python scripts in scripts/: unit tests of the log parsing, objective and plots on the
# fixed files in tests/data/scripts (skipped, 77, without matplotlib), and the demo end
# to end on a small simulated Tree (root + ip netns + the venv; skipped, 77, otherwise).
# Both use BUILD_DIR/venv/bin/python when it exists at test time (scripts/setup_python.sh).
find_package(Python3 COMPONENTS Interpreter)
if(NOT Python3_EXECUTABLE)
  return()
endif()
set(cplslam_scripts_runner bash ${CMAKE_CURRENT_SOURCE_DIR}/scripts/with_python.sh
    ${CMAKE_BINARY_DIR}/venv "${CPLSLAM_PYTHON},${Python3_EXECUTABLE}")

add_test(NAME scripts_plots_unit
  COMMAND ${cplslam_scripts_runner} ${CMAKE_CURRENT_SOURCE_DIR}/scripts/plots_test.py
          ${CMAKE_CURRENT_BINARY_DIR}/scripts_plots)
set_tests_properties(scripts_plots_unit PROPERTIES
  LABELS unit SKIP_RETURN_CODE 77 TIMEOUT 60
  ENVIRONMENT "CPLSLAM_LCMTYPES_PYTHON_DIR=${CPLSLAM_LCMTYPES_PYTHON_DIR}")

if(TARGET cplslamd AND TARGET cplslam-replay)
  add_test(NAME scripts_demo_e2e
    COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/scripts/demo_e2e.sh ${CMAKE_BINARY_DIR}
            ${CMAKE_CURRENT_BINARY_DIR}/scripts_demo_e2e)
  set_tests_properties(scripts_demo_e2e PROPERTIES
    LABELS integration SKIP_RETURN_CODE 77 TIMEOUT 120 RUN_SERIAL TRUE)
endif()
