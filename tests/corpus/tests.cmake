# Bad-input corpus (tests/corpus/README.md): g2o/TORO files through the parser
# and cplslam-solve, raw LCM messages through the daemon's validator.
if(NOT TARGET cplslam_daemon_lib OR NOT TARGET cplslam-solve)
  return()
endif()
cplslam_test_binary(corpus_tests corpus cplslam_daemon_lib)
if(TARGET corpus_tests)
  target_compile_definitions(corpus_tests PRIVATE
    CPLSLAM_CORPUS_DIR="${CMAKE_CURRENT_SOURCE_DIR}/corpus"
    CPLSLAM_SOLVE_BIN="$<TARGET_FILE:cplslam-solve>")
  add_dependencies(corpus_tests cplslam-solve)
endif()

# Writes the raw LCM inputs of tests/corpus/lcm (by hand: build the target,
# run it with that folder). Not part of `all`.
add_executable(make_lcm_corpus EXCLUDE_FROM_ALL ${CMAKE_CURRENT_SOURCE_DIR}/corpus/tools/make_lcm_corpus.cpp)
target_link_libraries(make_lcm_corpus PRIVATE cplslam_lcmtypes)
