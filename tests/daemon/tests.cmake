# Daemon tests. Unit tests (tests/daemon/*_test.cpp) need no solver; the
# in-process daemon tests (tests/daemon/inprocess/) and the two-process
# multicast test need cplslamd's solver side (IncrementalSolver in core).
if(NOT TARGET cplslam_daemon_base)
  return()
endif()

cplslam_test_binary(daemon_tests daemon cplslam_daemon_base)
if(TARGET daemon_tests)
  target_include_directories(daemon_tests PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/daemon)
  if(CPLSLAM_TSAN)
    target_sources(daemon_tests PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/tsan/glib_sync_for_tsan.c)
  endif()
endif()

if(NOT TARGET cplslam_daemon_lib)
  return()
endif()

cplslam_test_binary(daemon_inprocess_tests daemon/inprocess cplslam_daemon_lib)
if(TARGET daemon_inprocess_tests)
  target_include_directories(daemon_inprocess_tests PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/daemon)
  if(CPLSLAM_TSAN)
    target_sources(daemon_inprocess_tests PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/tsan/glib_sync_for_tsan.c)
  endif()
endif()

# Test publisher/checker for the two-process test.
add_executable(cplslam_test_publisher ${CMAKE_CURRENT_SOURCE_DIR}/daemon/tools/test_publisher.cpp)
target_link_libraries(cplslam_test_publisher PRIVATE cplslam_lcmtypes)
target_include_directories(cplslam_test_publisher PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/daemon)

# cplslamd and the publisher as two processes over UDP multicast (ttl=0), inside
# a private network namespace the script creates and deletes. Needs root and
# `ip netns`; skipped (exit 77) otherwise.
add_test(NAME daemon_multicast_two_process
  COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/daemon/multicast_two_process.sh
          $<TARGET_FILE:cplslamd> $<TARGET_FILE:cplslam_test_publisher>
          ${CMAKE_CURRENT_BINARY_DIR}/daemon_multicast)
set_tests_properties(daemon_multicast_two_process PROPERTIES
  LABELS integration SKIP_RETURN_CODE 77 TIMEOUT 120 RUN_SERIAL TRUE)

# Clean exit on SIGINT/SIGTERM (memq://, no network).
add_test(NAME daemon_signal_exit
  COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/daemon/signal_exit.sh
          $<TARGET_FILE:cplslamd> ${CMAKE_CURRENT_BINARY_DIR}/daemon_signal)
set_tests_properties(daemon_signal_exit PROPERTIES LABELS integration TIMEOUT 60)

# Journal crash/restart: cplslamd killed with SIGKILL at random points of a
# stream, restarted on the same journal; the final map must equal an
# uninterrupted run's. UDP multicast (ttl=0) in a private netns the script
# creates and deletes; needs root, skipped (77) otherwise.
add_executable(cplslam_stream_publisher ${CMAKE_CURRENT_SOURCE_DIR}/daemon/tools/stream_publisher.cpp)
target_link_libraries(cplslam_stream_publisher PRIVATE cplslam_lcmtypes)
target_include_directories(cplslam_stream_publisher PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/daemon)
add_test(NAME daemon_journal_crash_restart
  COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/daemon/journal_crash_restart.sh
          $<TARGET_FILE:cplslamd> $<TARGET_FILE:cplslam_stream_publisher>
          ${CMAKE_CURRENT_BINARY_DIR}/daemon_journal 4)
set_tests_properties(daemon_journal_crash_restart PROPERTIES
  LABELS integration SKIP_RETURN_CODE 77 TIMEOUT 300 RUN_SERIAL TRUE)

# A burst of a few thousand measurements, unpaced, nothing resent: every first
# transmission must reach the map (LCM receive queue and socket buffer sized
# for it). UDP multicast (ttl=0) in a private netns; skipped (77) without root.
add_test(NAME daemon_multicast_burst
  COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/daemon/multicast_burst.sh
          $<TARGET_FILE:cplslamd> $<TARGET_FILE:cplslam_stream_publisher>
          ${CMAKE_CURRENT_BINARY_DIR}/daemon_burst)
set_tests_properties(daemon_multicast_burst PROPERTIES
  LABELS integration SKIP_RETURN_CODE 77 TIMEOUT 120 RUN_SERIAL TRUE)
