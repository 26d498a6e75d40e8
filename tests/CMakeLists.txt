# The installed package, built and used by a consumer project (also in a core-only build).
include(package.cmake)
if(ILOGMR_CORE_ONLY)
  return()
endif()

find_package(GTest REQUIRED)

set(ILOGMR_SARCOS_DIR "${CMAKE_SOURCE_DIR}/../shared/data/sarcos" CACHE PATH "Folder holding sarcos_inv_test.csv.gz")

# ilogmr_add_test(<name> SOURCES ... LIBS ... [LABELS ...] [TIMEOUT s])
# One gtest executable per test file, named after its subject (gmm_test.cpp -> gmm_test).
function(ilogmr_add_test name)
  cmake_parse_arguments(T "" "TIMEOUT" "SOURCES;LIBS;LABELS" ${ARGN})
  add_executable(${name} ${T_SOURCES})
  ilogmr_target_defaults(${name})
  target_include_directories(${name} PRIVATE ${PROJECT_SOURCE_DIR}/src)  # white-box: internal headers too
  target_link_libraries(${name} PRIVATE ${T_LIBS} GTest::gtest GTest::gtest_main Threads::Threads)
  target_compile_definitions(${name} PRIVATE ILOGMR_SARCOS_DIR="${ILOGMR_SARCOS_DIR}"
                                             ILOGMR_BIN_DIR="${CMAKE_BINARY_DIR}/bin"
                                             ILOGMR_SOURCE_DIR="${CMAKE_SOURCE_DIR}")
  set_target_properties(${name} PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/tests)
  add_test(NAME ${name} COMMAND ${name})
  if(NOT T_TIMEOUT)
    set(T_TIMEOUT 300)
  endif()
  set_tests_properties(${name} PROPERTIES TIMEOUT ${T_TIMEOUT} LABELS "${T_LABELS}")
endfunction()

# ilogmr_add_script_test(<name> <script> [LABELS ...]) : a bash script test run from the source tree.
function(ilogmr_add_script_test name script)
  cmake_parse_arguments(T "" "TIMEOUT" "LABELS" ${ARGN})
  add_test(NAME ${name} COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/${script})
  if(NOT T_TIMEOUT)
    set(T_TIMEOUT 600)
  endif()
  set_tests_properties(${name} PROPERTIES TIMEOUT ${T_TIMEOUT} LABELS "script;${T_LABELS}"
    ENVIRONMENT "ILOGMR_BIN=${CMAKE_BINARY_DIR}/bin;ILOGMR_SOURCE=${CMAKE_SOURCE_DIR};ILOGMR_BUILD=${CMAKE_BINARY_DIR};PYTHONPATH=${ILOGMR_LCM_PYTHONPATH};ILOGMR_PYTHON=${ILOGMR_PYTHON};ILOGMR_SARCOS_DIR=${ILOGMR_SARCOS_DIR}")
endfunction()

# Each area registers its own tests in its own file, so areas never edit each other's lists.
include(core.cmake)
include(protocol.cmake)
include(sim.cmake)
include(controller.cmake)
include(tools.cmake)
include(sarcos.cmake)
include(experiment.cmake)
include(reliability.cmake)
include(bench.cmake)
include(studio.cmake)
include(python.cmake)
include(java.cmake)
