# Tests of the browser studio (tools/studio, tools/studio-web/): Python with the project venv.
# ilogmr_add_studio_test(<name> <script> [TIMEOUT s]): runs tests/<script> with ${ILOGMR_PYTHON}; exit 77 skips.
function(ilogmr_add_studio_test name script)
  cmake_parse_arguments(T "" "TIMEOUT" "" ${ARGN})
  if(NOT T_TIMEOUT)
    set(T_TIMEOUT 300)
  endif()
  add_test(NAME ${name} COMMAND ${ILOGMR_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/${script})
  set_tests_properties(${name} PROPERTIES TIMEOUT ${T_TIMEOUT} LABELS "studio" SKIP_RETURN_CODE 77
    ENVIRONMENT "ILOGMR_BIN=${CMAKE_BINARY_DIR}/bin;ILOGMR_SOURCE=${CMAKE_SOURCE_DIR};ILOGMR_BUILD=${CMAKE_BINARY_DIR};PYTHONPATH=${ILOGMR_LCM_PYTHONPATH};ILOGMR_PYTHON=${ILOGMR_PYTHON};ILOGMR_TEST_OUT=${CMAKE_BINARY_DIR}/tests/${name}")
endfunction()

# The bridge's WebSocket message decoder: property and fuzz test (hypothesis), no processes.
ilogmr_add_studio_test(studio_decoder_test studio_decoder_test.py TIMEOUT 300)
# The bridge's teaching logic against a fake LCM and a simulated hand: the teacher's rules, no processes.
ilogmr_add_studio_test(studio_bridge_test studio_bridge_test.py TIMEOUT 120)
# Bad WebSocket input counted; a complete stroke stored; a browser killed mid-stroke stores nothing.
ilogmr_add_studio_test(studio_disconnect_test studio_disconnect_test.py TIMEOUT 300)
# The real-browser test: headless Chromium teaches two tasks by pointer, reproduces each on a new scene,
# checks on the bus. Screenshots: build/tests/studio_browser_test/. Skipped (77) only without Chromium.
ilogmr_add_studio_test(studio_browser_test studio_browser_test.py TIMEOUT 400)
