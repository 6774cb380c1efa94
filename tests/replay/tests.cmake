# Replay tests (included by tests/CMakeLists.txt). Everything in
# tests/replay/*_test.cpp goes into one binary, replay_tests.
if(TARGET cplslam_replay_lib)
  set(replay_test_libs cplslam_replay_lib)
  if(TARGET cplslam_replay_mrpt)
    find_package(mrpt-obs QUIET)
    find_package(mrpt-poses QUIET)
    find_package(mrpt-graphs QUIET)
    list(APPEND replay_test_libs cplslam_replay_mrpt mrpt::obs mrpt::poses)
    if(TARGET mrpt::graphs)
      list(APPEND replay_test_libs mrpt::graphs)
    endif()
  endif()
  if(TARGET cplslam_replay_lcm)
    list(APPEND replay_test_libs cplslam_replay_lcm)
  endif()
  cplslam_test_binary(replay_tests replay ${replay_test_libs})
  if(TARGET replay_tests)
    if(TARGET mrpt::graphs)
      target_compile_definitions(replay_tests PRIVATE CPLSLAM_REPLAY_HAVE_MRPT_GRAPHS=1)
    endif()
    target_compile_definitions(replay_tests PRIVATE
      CPLSLAM_REPLAY_DATA_DIR="${CMAKE_SOURCE_DIR}/replay/data"
      CPLSLAM_MRPT_DATASET_DIR="/usr/share/mrpt/datasets")
  endif()
endif()

# The program itself (no network: log-only streams).
if(TARGET cplslam-replay AND TARGET cplslam_replay_lcm)
  add_test(NAME replay_cli
    COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/replay/cli_test.sh
      $<TARGET_FILE:cplslam-replay> ${CPLSLAM_DATASET_DIR})
  set_tests_properties(replay_cli PROPERTIES LABELS unit TIMEOUT 120)
endif()

# End to end over UDP multicast in a private network namespace (root only; the
# script exits 77 = skipped otherwise). Label "integration": exclude with -LE integration.
if(TARGET cplslam-replay AND TARGET cplslamd AND TARGET cplslam-solve AND TARGET cplslam_replay_lcm)
  add_test(NAME replay_e2e_netns_lockstep
    COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/replay/e2e_netns.sh
      $<TARGET_FILE:cplslam-replay> $<TARGET_FILE:cplslamd> $<TARGET_FILE:cplslam-solve>
      ${CPLSLAM_DATASET_DIR}/intel.g2o ${CPLSLAM_DATASET_DIR}/victoriaPark.g2o)
  set_tests_properties(replay_e2e_netns_lockstep PROPERTIES
    LABELS integration SKIP_RETURN_CODE 77 TIMEOUT 1800 RUN_SERIAL TRUE)
  # 5 % of the first transmissions dropped on purpose: the replayer resends what
  # the daemon's gap reports list, and the final map is still the batch optimum.
  add_test(NAME replay_e2e_netns_loss_resend
    COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/replay/e2e_netns.sh
      $<TARGET_FILE:cplslam-replay> $<TARGET_FILE:cplslamd> $<TARGET_FILE:cplslam-solve>
      ${CPLSLAM_DATASET_DIR}/MITb.g2o)
  set_tests_properties(replay_e2e_netns_loss_resend PROPERTIES
    ENVIRONMENT "REPLAY_ARGS=--batch 1 --drop 0.05 --seed 5;DAEMON_ARGS=--status-period 0.2"
    LABELS integration SKIP_RETURN_CODE 77 TIMEOUT 600 RUN_SERIAL TRUE)
endif()

# A rawlog written by MRPT's simul-landmarks (mrpt-apps): load, write g2o, solve.
if(TARGET cplslam-replay AND TARGET cplslam-solve AND TARGET cplslam_replay_mrpt)
  add_test(NAME replay_simul_landmarks_rawlog
    COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/replay/simul_landmarks.sh
      $<TARGET_FILE:cplslam-replay> $<TARGET_FILE:cplslam-solve>)
  set_tests_properties(replay_simul_landmarks_rawlog PROPERTIES LABELS unit SKIP_RETURN_CODE 77 TIMEOUT 120)
endif()
