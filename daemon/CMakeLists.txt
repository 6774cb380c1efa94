# cplslamd: the LCM daemon. The logic lives in cplslam_daemon_lib so tests can
# drive it in-process; main.cpp only parses flags and handles signals.
# cplslam_daemon_base has no dependency on the solver (validation, queue,
# counters, log, messages, flags, LCM transport) and is what the unit tests link.
find_package(Threads REQUIRED)

add_library(cplslam_daemon_base STATIC
  message_validator.cpp
  measurement_queue.cpp
  daemon_stats.cpp
  messages.cpp
  update_log.cpp
  options.cpp
  lcm_transport.cpp
  journal.cpp
  journal_compaction.cpp
  journal_file.cpp
  gap_tracker.cpp
  idle_priority.cpp
)
target_include_directories(cplslam_daemon_base PUBLIC ${CMAKE_SOURCE_DIR})
target_link_libraries(cplslam_daemon_base PUBLIC cplslam_core cplslam_json cplslam_lcmtypes Threads::Threads)

add_library(cplslam_daemon_lib STATIC
  solver_worker.cpp
  daemon.cpp
)
target_link_libraries(cplslam_daemon_lib PUBLIC cplslam_daemon_base)

add_executable(cplslamd main.cpp allocator_tuning.cpp)
target_link_libraries(cplslamd PRIVATE cplslam_daemon_lib)
install(TARGETS cplslamd RUNTIME DESTINATION bin)
