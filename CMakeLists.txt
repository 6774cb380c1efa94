cmake_minimum_required(VERSION 3.16)
project(cplslam VERSION 0.1.0 LANGUAGES C CXX)

# Release by default: the solver's speed is part of the product.
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()
set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_POSITION_INDEPENDENT_CODE ON)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)

option(CPLSLAM_BUILD_TESTS "Build the GoogleTest suite" ON)
option(CPLSLAM_BUILD_DAEMON "Build lcmtypes and the LCM daemon" ON)
option(CPLSLAM_BUILD_REPLAY "Build the MRPT-based replayer" ON)
# libFuzzer targets (tests/fuzz/, clang only). Instruments everything built
# here with coverage, AddressSanitizer and UndefinedBehaviorSanitizer, so the
# same build also runs the unit tests under the sanitizers (scripts/ci_sanitizers.sh).
option(CPLSLAM_FUZZ "Build the libFuzzer targets with ASan + UBSan everywhere (clang)" OFF)

# Shared datasets live beside the project, never inside it.
set(CPLSLAM_DATASET_DIR "${CMAKE_SOURCE_DIR}/../shared/datasets/2D"
    CACHE PATH "Folder with the public planar benchmark .g2o files")

add_compile_options(-Wall -Wextra -Wpedantic)
if(CPLSLAM_FUZZ)
  if(NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
    message(FATAL_ERROR "CPLSLAM_FUZZ needs clang (e.g. -DCMAKE_CXX_COMPILER=clang++ "
                        "-DCMAKE_C_COMPILER=clang; Debian packages clang, libclang-rt-14-dev)")
  endif()
  add_compile_options(-fsanitize=fuzzer-no-link,address,undefined -fno-sanitize-recover=all
                      -fno-omit-frame-pointer)
  add_link_options(-fsanitize=address,undefined)
endif()
# ThreadSanitizer for everything built here (scripts/ci_thread_sanitizer.sh).
# The daemon's test binaries also get GLib's GMutex/GCond on pthreads
# (tests/tsan/), or LCM's memq:// hand-offs would all be reported as races.
option(CPLSLAM_TSAN "Build with -fsanitize=thread (not with CPLSLAM_FUZZ)" OFF)
if(CPLSLAM_TSAN)
  if(CPLSLAM_FUZZ)
    message(FATAL_ERROR "CPLSLAM_TSAN and CPLSLAM_FUZZ cannot be combined (ThreadSanitizer excludes ASan)")
  endif()
  add_compile_options(-fsanitize=thread -fno-omit-frame-pointer)
  add_link_options(-fsanitize=thread)
endif()

find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(PkgConfig REQUIRED)

# CHOLMOD (SuiteSparse): Debian ships neither a CMake package nor a .pc file.
find_path(CHOLMOD_INCLUDE_DIR cholmod.h PATH_SUFFIXES suitesparse REQUIRED)
find_library(CHOLMOD_LIBRARY cholmod REQUIRED)
find_library(SUITESPARSECONFIG_LIBRARY suitesparseconfig REQUIRED)
add_library(cholmod_external INTERFACE)
target_include_directories(cholmod_external INTERFACE ${CHOLMOD_INCLUDE_DIR})
target_link_libraries(cholmod_external INTERFACE ${CHOLMOD_LIBRARY} ${SUITESPARSECONFIG_LIBRARY})

# Spectra: header-only Lanczos eigensolvers.
find_path(SPECTRA_INCLUDE_DIR Spectra/SymEigsSolver.h REQUIRED)

enable_testing()

add_subdirectory(core)
if(CPLSLAM_BUILD_DAEMON AND EXISTS ${CMAKE_SOURCE_DIR}/lcmtypes/CMakeLists.txt)
  add_subdirectory(lcmtypes)
endif()
if(CPLSLAM_BUILD_DAEMON AND EXISTS ${CMAKE_SOURCE_DIR}/daemon/CMakeLists.txt)
  add_subdirectory(daemon)
endif()
if(CPLSLAM_BUILD_REPLAY AND EXISTS ${CMAKE_SOURCE_DIR}/replay/CMakeLists.txt)
  add_subdirectory(replay)
endif()
if(CPLSLAM_BUILD_TESTS)
  add_subdirectory(tests)
endif()
