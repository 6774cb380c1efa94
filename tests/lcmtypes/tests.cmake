# Generated LCM message types: C++ round trips, and C++ <-> Python wire
# compatibility (the generated Python needs only the standard library).
if(NOT TARGET cplslam_lcmtypes)
  return()
endif()

cplslam_test_binary(lcmtypes_tests lcmtypes cplslam_lcmtypes)

add_executable(lcmtypes_codec ${CMAKE_CURRENT_SOURCE_DIR}/lcmtypes/tools/lcmtypes_codec.cpp)
target_link_libraries(lcmtypes_codec PRIVATE cplslam_lcmtypes)

# A Python with the `lcm` wheel (e.g. a venv) also checks a memq round trip.
find_package(Python3 COMPONENTS Interpreter)
set(CPLSLAM_PYTHON "${Python3_EXECUTABLE}" CACHE FILEPATH
    "Python used by Python tests (a venv with scripts/requirements.txt, or the system python3)")
if(CPLSLAM_PYTHON)
  add_test(NAME lcmtypes_python_wire_compat
    COMMAND ${CPLSLAM_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/lcmtypes/python_types_test.py
            $<TARGET_FILE:lcmtypes_codec> ${CMAKE_CURRENT_BINARY_DIR}/lcmtypes_python)
  set_tests_properties(lcmtypes_python_wire_compat PROPERTIES
    LABELS unit
    ENVIRONMENT "PYTHONPATH=${CPLSLAM_LCMTYPES_PYTHON_DIR}")
endif()
