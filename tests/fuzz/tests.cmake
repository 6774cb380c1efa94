# libFuzzer targets (-DCPLSLAM_FUZZ=ON with clang; see the top-level option,
# which instruments the whole build). Run them with scripts/ci_sanitizers.sh,
# or by hand: BUILD/tests/fuzz_graph_reader -max_total_time=60 CORPUS_DIR
# (seeds: tests/corpus/g2o and tests/data for the reader, tests/corpus/lcm
# for the validator).
if(NOT CPLSLAM_FUZZ)
  return()
endif()
function(cplslam_fuzzer name)
  add_executable(${name} ${CMAKE_CURRENT_LIST_DIR}/${name}.cpp)
  target_link_libraries(${name} PRIVATE ${ARGN})
  target_link_options(${name} PRIVATE -fsanitize=fuzzer)
endfunction()
cplslam_fuzzer(fuzz_graph_reader cplslam_core)
if(TARGET cplslam_daemon_base)
  cplslam_fuzzer(fuzz_message_validator cplslam_daemon_base)
  cplslam_fuzzer(fuzz_journal cplslam_daemon_base)
endif()
