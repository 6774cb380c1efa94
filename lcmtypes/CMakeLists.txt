# LCM message types, generated at build time with lcm-gen:
#   C++ headers  -> ${CPLSLAM_LCMTYPES_CPP_DIR}/cplslam/*.hpp  (target cplslam_lcmtypes)
#   Python       -> ${CPLSLAM_LCMTYPES_PYTHON_DIR}/cplslam/*.py (put the dir on PYTHONPATH)
# Debian's LCM ships a pkg-config file but no CMake package.
pkg_check_modules(LCM REQUIRED IMPORTED_TARGET lcm)
find_program(LCM_GEN_EXECUTABLE lcm-gen)
if(NOT LCM_GEN_EXECUTABLE)
  message(FATAL_ERROR "lcm-gen not found (Debian package liblcm-bin)")
endif()

set(cplslam_lcm_types
  pose_measurement_t
  landmark_measurement_t
  measurement_batch_t
  certified_map_t
  status_t
  gap_report_t
)

set(cpp_dir ${CMAKE_CURRENT_BINARY_DIR}/cpp)
set(py_dir ${CMAKE_CURRENT_BINARY_DIR}/python)
set(lcm_sources "")
set(cpp_outputs "")
set(py_outputs ${py_dir}/cplslam/__init__.py)
foreach(type ${cplslam_lcm_types})
  list(APPEND lcm_sources ${CMAKE_CURRENT_SOURCE_DIR}/${type}.lcm)
  list(APPEND cpp_outputs ${cpp_dir}/cplslam/${type}.hpp)
  list(APPEND py_outputs ${py_dir}/cplslam/${type}.py)
endforeach()

add_custom_command(
  OUTPUT ${cpp_outputs}
  COMMAND ${CMAKE_COMMAND} -E make_directory ${cpp_dir}
  COMMAND ${LCM_GEN_EXECUTABLE} -x --cpp-hpath ${cpp_dir} ${lcm_sources}
  DEPENDS ${lcm_sources}
  COMMENT "lcm-gen: C++ headers for cplslam message types"
  VERBATIM)

# lcm-gen -p appends to an existing __init__.py, so the package is rebuilt from scratch.
add_custom_command(
  OUTPUT ${py_outputs}
  COMMAND ${CMAKE_COMMAND} -E rm -rf ${py_dir}/cplslam
  COMMAND ${CMAKE_COMMAND} -E make_directory ${py_dir}
  COMMAND ${LCM_GEN_EXECUTABLE} -p --ppath ${py_dir} ${lcm_sources}
  DEPENDS ${lcm_sources}
  COMMENT "lcm-gen: Python modules for cplslam message types"
  VERBATIM)

add_custom_target(cplslam_lcmtypes_gen ALL DEPENDS ${cpp_outputs} ${py_outputs})

# Consumers link this: generated headers (#include <cplslam/pose_measurement_t.hpp>) + liblcm.
add_library(cplslam_lcmtypes INTERFACE)
add_dependencies(cplslam_lcmtypes cplslam_lcmtypes_gen)
# SYSTEM: lcm-gen output is not -Wpedantic clean (void* vs function pointer compare).
target_include_directories(cplslam_lcmtypes SYSTEM INTERFACE ${cpp_dir})
target_link_libraries(cplslam_lcmtypes INTERFACE PkgConfig::LCM)
# GCC reports lcm-gen's decode() (msg_hash read after an early-return path it
# cannot follow) where it is inlined, which SYSTEM does not silence.
target_compile_options(cplslam_lcmtypes INTERFACE
  $<$<CXX_COMPILER_ID:GNU>:-Wno-maybe-uninitialized>)
define_property(TARGET PROPERTY CPLSLAM_LCMTYPES_PYTHON_DIR
  BRIEF_DOCS "Folder to put on PYTHONPATH for 'import cplslam'"
  FULL_DOCS "Generated Python modules of the cplslam LCM types live in <dir>/cplslam.")
set_target_properties(cplslam_lcmtypes PROPERTIES
  CPLSLAM_LCMTYPES_PYTHON_DIR ${py_dir})

# Also as cache-free variables in the parent scope, for tests and scripts.
set(CPLSLAM_LCMTYPES_CPP_DIR ${cpp_dir} PARENT_SCOPE)
set(CPLSLAM_LCMTYPES_PYTHON_DIR ${py_dir} PARENT_SCOPE)
