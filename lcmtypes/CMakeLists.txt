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

# Java types and a jar (for lcm-spy, see README.md), when a JDK and an lcm.jar are present:
# build/java/ilogmr-lcmtypes.jar, from lcm-gen --java output in build/gen/java.
find_package(Java 11 COMPONENTS Development QUIET)
# lcm.jar: -DILOGMR_LCM_JAR=..., else the venv's lcm package's (the one its lcm-spy runs), else Debian's.
file(GLOB ilogmr_venv_lcm_jar ${CMAKE_SOURCE_DIR}/.venv/lib/python3*/site-packages/share/java/lcm.jar)
if(NOT ILOGMR_LCM_JAR)
  if(ilogmr_venv_lcm_jar)
    list(GET ilogmr_venv_lcm_jar 0 ILOGMR_LCM_JAR)
  elseif(EXISTS /usr/share/java/lcm.jar)
    set(ILOGMR_LCM_JAR /usr/share/java/lcm.jar)
  endif()
endif()
if(Java_FOUND AND ILOGMR_LCM_JAR)
  include(UseJava)
  set(gen_java ${CMAKE_BINARY_DIR}/gen/java)
  set(java_outputs "")
  foreach(f ${ILOGMR_LCM_FILES})
    get_filename_component(name ${f} NAME_WE)
    list(APPEND java_outputs ${gen_java}/ilogmr/${name}.java)
  endforeach()
  add_custom_command(
    OUTPUT ${java_outputs}
    COMMAND ${CMAKE_COMMAND} -E make_directory ${gen_java}
    COMMAND ${LCM_GEN} --java --jpath ${gen_java} ${ILOGMR_LCM_FILES}
    DEPENDS ${ILOGMR_LCM_FILES}
    COMMENT "lcm-gen: Java types for lcmtypes/")
  add_jar(ilogmr_lcmtypes_java SOURCES ${java_outputs} INCLUDE_JARS ${ILOGMR_LCM_JAR}
          OUTPUT_NAME ilogmr-lcmtypes OUTPUT_DIR ${CMAKE_BINARY_DIR}/java)
  set(ILOGMR_LCM_TYPES_JAR ${CMAKE_BINARY_DIR}/java/ilogmr-lcmtypes.jar PARENT_SCOPE)
  set(ILOGMR_LCM_JAR ${ILOGMR_LCM_JAR} PARENT_SCOPE)
  message(STATUS "LCM Java types: build/java/ilogmr-lcmtypes.jar (against ${ILOGMR_LCM_JAR})")
else()
  message(STATUS "LCM Java types: skipped (JDK found: ${Java_FOUND}; lcm.jar: ${ILOGMR_LCM_JAR})")
endif()
