# SARCOS benchmark tests (LABELS sarcos) of ilogmr::sarcos (tools/sarcos). They need the data
# folder ILOGMR_SARCOS_DIR; without the data they skip with a message (ctest shows them as skipped).
ilogmr_add_test(sarcos_test SOURCES sarcos_test.cpp LIBS ilogmr::sarcos LABELS sarcos TIMEOUT 300)
target_compile_definitions(sarcos_test PRIVATE ILOGMR_PYTHON="${ILOGMR_PYTHON}")
set_tests_properties(sarcos_test PROPERTIES SKIP_REGULAR_EXPRESSION "\\[  SKIPPED \\]")

ilogmr_add_script_test(sarcos_cli_test sarcos_cli_test.sh LABELS sarcos TIMEOUT 600)
set_tests_properties(sarcos_cli_test PROPERTIES SKIP_RETURN_CODE 77)

# The GPR peer's marginal-likelihood optimiser (tools/py/gpr_ard.py) against scikit-learn's (no data needed).
add_test(NAME sarcos_gpr_test COMMAND ${ILOGMR_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/sarcos_gpr_test.py)
set_tests_properties(sarcos_gpr_test PROPERTIES LABELS "sarcos;python" TIMEOUT 120)
