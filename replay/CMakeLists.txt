# cplslam-replay: the simulator, the online order of a graph, the MRPT rawlog
# loader and the LCM streamer. See replay/README.md.

# Simulator + online order: core only (no LCM, no MRPT).
add_library(cplslam_replay_lib
  simulator.cpp
  online_order.cpp
  graph_writer.cpp
)
target_include_directories(cplslam_replay_lib PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(cplslam_replay_lib PUBLIC cplslam_core)

# MRPT rawlogs (CRawlog, CPose2D / CPosePDFGaussian algebra).
find_package(mrpt-obs QUIET)
find_package(mrpt-poses QUIET)
find_package(mrpt-graphs QUIET)
if(TARGET mrpt::obs AND TARGET mrpt::poses)
  add_library(cplslam_replay_mrpt rawlog_loader.cpp)
  target_include_directories(cplslam_replay_mrpt PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
  target_link_libraries(cplslam_replay_mrpt PUBLIC cplslam_core PRIVATE mrpt::obs mrpt::poses)
  target_compile_definitions(cplslam_replay_mrpt PUBLIC CPLSLAM_REPLAY_HAVE_MRPT=1)
else()
  message(WARNING "cplslam-replay: MRPT (mrpt-obs, mrpt-poses) not found, rawlog input disabled")
endif()

# LCM wiring (messages from lcmtypes/).
if(TARGET cplslam_lcmtypes)
  add_library(cplslam_replay_lcm lcm_stream.cpp)
  target_include_directories(cplslam_replay_lcm PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
  target_link_libraries(cplslam_replay_lcm PUBLIC cplslam_replay_lib cplslam_lcmtypes)
  target_compile_definitions(cplslam_replay_lcm PUBLIC CPLSLAM_REPLAY_HAVE_LCM=1)
endif()

add_executable(cplslam-replay main.cpp)
target_link_libraries(cplslam-replay PRIVATE cplslam_replay_lib)
if(TARGET cplslam_replay_mrpt)
  target_link_libraries(cplslam-replay PRIVATE cplslam_replay_mrpt)
endif()
if(TARGET cplslam_replay_lcm)
  target_link_libraries(cplslam-replay PRIVATE cplslam_replay_lcm)
endif()
