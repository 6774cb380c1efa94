# The solver library: Eigen, CHOLMOD and Spectra only (no LCM, no MRPT).
add_library(cplslam_core
  src/measurement.cpp
  src/measurement_graph.cpp
  src/graph_reader.cpp
)
target_include_directories(cplslam_core
  PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include
  PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/src ${SPECTRA_INCLUDE_DIR})
target_link_libraries(cplslam_core PUBLIC Eigen3::Eigen PRIVATE cholmod_external)
