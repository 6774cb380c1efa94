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

# Further modules add their own subfolders' CMake fragments.
file(GLOB fragments CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*/tests.cmake)
foreach(fragment ${fragments})
  include(${fragment})
endforeach()
