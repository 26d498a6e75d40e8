# SARCOS benchmark tests (LABELS sarcos) of ilogmr::sarcos (tools/sarcos). They need the data
# folder ILOGMR_SARCOS_DIR; without the data they skip with a message (ctest shows them as skipped).
ilogmr_add_test(sarcos_test SOURCES sarcos_test.cpp LIBS ilogmr::sarcos LABELS sarcos TIMEOUT 300)
target_compile_definitions(sarcos_test PRIVATE ILOGMR_PYTHON="${ILOGMR_PYTHON}")
set_tests_properties(sarcos_test PROPERTIES SKIP_REGULAR_EXPRESSION "\\[  SKIPPED \\]")

ilogmr_add_script_test(sarcos_cli_test sarcos_cli_test.sh LABELS sarcos TIMEOUT 600)
set_tests_properties(sarcos_cli_test PROPERTIES SKIP_RETURN_CODE 77)
