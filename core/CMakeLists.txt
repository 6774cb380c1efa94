# The solver library: Eigen, CHOLMOD and Spectra only (no LCM, no MRPT);
# threads for the incremental solver's background re-ordering.
find_package(Threads REQUIRED)
add_library(cplslam_core
  src/measurement.cpp
  src/measurement_graph.cpp
  src/graph_reader.cpp
  src/subtree_partition.cpp
  src/second_thread.cpp
  src/cholesky_symbolic.cpp
  src/up_looking_cholesky.cpp
  src/sparse_cholesky.cpp
  src/fill_ordering.cpp
  src/problem_matrices.cpp
  src/background_reordering.cpp
  src/data_matrix.cpp
  src/augmented_system.cpp
  src/preconditioner.cpp
  src/updated_preconditioner.cpp
  src/trust_region.cpp
  src/certificate.cpp
  src/initialization.cpp
  src/rounding.cpp
  src/staircase.cpp
  src/objective.cpp
  src/solver_options.cpp
  src/solver.cpp
  src/incremental_solver.cpp
  src/relaxation_exactness.cpp
)
target_include_directories(cplslam_core
  PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include
  PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/src ${SPECTRA_INCLUDE_DIR})
target_link_libraries(cplslam_core PUBLIC Eigen3::Eigen Threads::Threads PRIVATE cholmod_external)
# Complex products by the textbook formula: without it GCC guards every
# complex multiply with an inf/NaN recovery branch (C99 Annex G) that keeps
# Eigen's sparse complex products from vectorizing. Inputs are validated
# finite, so the recovery never applies.
if(CMAKE_CXX_COMPILER_ID STREQUAL "GNU")
  target_compile_options(cplslam_core PRIVATE -fcx-limited-range)
endif()

# JSON text, shared by cplslam-solve and cplslamd's log (no solver code).
add_library(cplslam_json STATIC tools/json_text.cpp)

# Batch command-line solver (does file output, so it lives outside the library).
add_executable(cplslam-solve tools/cplslam_solve.cpp tools/solution_writer.cpp)
target_include_directories(cplslam-solve PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/tools)
target_link_libraries(cplslam-solve PRIVATE cplslam_core cplslam_json)
install(TARGETS cplslam-solve RUNTIME DESTINATION bin)

# timeX-style benchmarks beside the module (not tests): incremental latency,
# and one solve of a backlog sent at once.
add_executable(time_incremental bench/time_incremental.cpp)
target_link_libraries(time_incremental PRIVATE cplslam_core)
add_executable(time_burst bench/time_burst.cpp)
target_link_libraries(time_burst PRIVATE cplslam_core)
