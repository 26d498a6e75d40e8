# Generates C++ and Python bindings for every lcmtypes/*.lcm into the build tree (never committed).
file(GLOB ILOGMR_LCM_FILES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.lcm)
set(gen_cpp ${CMAKE_BINARY_DIR}/gen/cpp)
set(gen_py ${CMAKE_BINARY_DIR}/gen/python)
set(outputs "")
foreach(f ${ILOGMR_LCM_FILES})
  get_filename_component(name ${f} NAME_WE)
  list(APPEND outputs ${gen_cpp}/ilogmr/${name}.hpp ${gen_py}/ilogmr/${name}.py)
endforeach()
add_custom_command(
  OUTPUT ${outputs}
  COMMAND ${CMAKE_COMMAND} -E make_directory ${gen_cpp} ${gen_py}
  COMMAND ${LCM_GEN} --cpp --cpp-hpath ${gen_cpp} ${ILOGMR_LCM_FILES}
  COMMAND ${LCM_GEN} --python --ppath ${gen_py} ${ILOGMR_LCM_FILES}
  DEPENDS ${ILOGMR_LCM_FILES}
  COMMENT "lcm-gen: C++ and Python bindings for lcmtypes/")
add_custom_target(ilogmr_lcmtypes_gen DEPENDS ${outputs})

add_library(ilogmr_lcmtypes INTERFACE)
add_library(ilogmr::lcmtypes ALIAS ilogmr_lcmtypes)
add_dependencies(ilogmr_lcmtypes ilogmr_lcmtypes_gen)
target_include_directories(ilogmr_lcmtypes SYSTEM INTERFACE ${gen_cpp})
target_link_libraries(ilogmr_lcmtypes INTERFACE PkgConfig::LCM)
# lcm-gen 1.3.1 decodes doubles by type-punning through integer pointers; with strict aliasing
# GCC -O2 may reorder those loads and return stale values (seen: arm_state_t.hand[1] == 0.0).
target_compile_options(ilogmr_lcmtypes INTERFACE -fno-strict-aliasing)
set(ILOGMR_LCM_PYTHONPATH ${gen_py} PARENT_SCOPE)
