# GoogleTest suite. Every tests/<module>/*_test.cpp is compiled into that
# module's test binary; tests are discovered by CTest. Files need no listing here.
find_package(GTest REQUIRED)
include(GoogleTest)

function(cplslam_test_binary name dir)
  file(GLOB sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/${dir}/*_test.cpp)
  if(NOT sources)
    return()
  endif()
  add_executable(${name} ${sources})
  target_link_libraries(${name} PRIVATE GTest::gtest GTest::gtest_main ${ARGN})
  target_compile_definitions(${name} PRIVATE
    CPLSLAM_DATASET_DIR="${CPLSLAM_DATASET_DIR}"
    CPLSLAM_TEST_DATA_DIR="${CMAKE_CURRENT_SOURCE_DIR}/data")
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60 PROPERTIES LABELS unit)
endfunction()

# Core: unit tests may include internals from core/src.
cplslam_test_binary(core_tests core cplslam_core)
if(TARGET cplslam_core)
  if(TARGET core_tests)
    target_include_directories(core_tests PRIVATE ${CMAKE_SOURCE_DIR}/core/src ${SPECTRA_INCLUDE_DIR})
    target_link_libraries(core_tests PRIVATE cholmod_external)
  endif()
endif()

# The kernels' baseline (SSE2) copies on a CPU that would take the AVX ones
# (core/src/complex_kernels.h): the factorization, solve and solver tests again.
if(TARGET core_tests)
  add_test(NAME core_kernels_baseline
           COMMAND core_tests --gtest_filter=ComplexKernels.*:UpLookingCholesky.*:SparseCholesky.*:Solver.*:IncrementalSolver.*)
  set_tests_properties(core_kernels_baseline PROPERTIES ENVIRONMENT CPLSLAM_KERNELS=baseline LABELS unit)
endif()
# ... and both copies give the same numbers bit for bit (batch and streamed
# solves of the demo's own data).
if(TARGET cplslam-solve AND TARGET time_incremental)
  add_test(NAME core_kernel_copies_agree
           COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/core/kernel_copies_agree.sh
                   $<TARGET_FILE:cplslam-solve> $<TARGET_FILE:time_incremental>
                   ${CMAKE_SOURCE_DIR}/replay/data/tree_demo.g2o)
  set_tests_properties(core_kernel_copies_agree PROPERTIES LABELS integration SKIP_RETURN_CODE 77 TIMEOUT 120)
endif()

# cplslam-solve's exactness check on a prefix of the demo's data (the
# library's verdicts are core_tests' RelaxationExactness.*), and its refusals.
if(TARGET cplslam-solve)
  set(demo_graph ${CMAKE_SOURCE_DIR}/replay/data/tree_demo.g2o)
  add_test(NAME core_solve_checks_exactness
           COMMAND cplslam-solve ${demo_graph} --first-poses 200 --check-exactness)
  set_tests_properties(core_solve_checks_exactness PROPERTIES LABELS integration
    PASS_REGULAR_EXPRESSION "200 poses, 27 landmarks.*CERTIFIED.*SDP relaxation  exact: certified.*rank 1")
  add_test(NAME core_solve_refuses_more_first_poses_than_the_graph_has
           COMMAND cplslam-solve ${demo_graph} --first-poses 3001)
  set_tests_properties(core_solve_refuses_more_first_poses_than_the_graph_has PROPERTIES LABELS integration
    PASS_REGULAR_EXPRESSION "--first-poses 3001: [^\n]*tree_demo.g2o has 3000 poses")
endif()

# Further modules add their own subfolders' CMake fragments.
file(GLOB fragments CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*/tests.cmake)
foreach(fragment ${fragments})
  include(${fragment})
endforeach()

# The same check's --json output, parsed (CPLSLAM_PYTHON comes from the
# lcmtypes fragment above).
if(TARGET cplslam-solve AND CPLSLAM_PYTHON)
  add_test(NAME core_solve_checks_exactness_in_json
           COMMAND ${CPLSLAM_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/core/check_exactness_json.py
                   $<TARGET_FILE:cplslam-solve> ${CMAKE_SOURCE_DIR}/replay/data/tree_demo.g2o)
  set_tests_properties(core_solve_checks_exactness_in_json PROPERTIES LABELS integration)
endif()
