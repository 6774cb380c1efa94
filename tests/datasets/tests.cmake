# Solves the 20 shared benchmarks (label "datasets"): certification and the
# known optima. Skips when ../shared/datasets/2D is absent.
add_executable(dataset_tests ${CMAKE_CURRENT_LIST_DIR}/dataset_solve_test.cpp)
target_link_libraries(dataset_tests PRIVATE GTest::gtest GTest::gtest_main cplslam_core)
target_compile_definitions(dataset_tests PRIVATE CPLSLAM_DATASET_DIR="${CPLSLAM_DATASET_DIR}")
gtest_discover_tests(dataset_tests DISCOVERY_TIMEOUT 60 PROPERTIES LABELS datasets TIMEOUT 300)
