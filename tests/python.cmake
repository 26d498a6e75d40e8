# The Python bindings (src/python): pytest on the module of this build (build/python), against the
# C++ library through predict_dump (the same doubles).
if(TARGET ilogmr_python)
  add_executable(predict_dump python/predict_dump.cpp)
  ilogmr_target_defaults(predict_dump)
  target_link_libraries(predict_dump PRIVATE ilogmr::core)
  set_target_properties(predict_dump PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/tests)
  add_test(NAME python_bindings_test COMMAND ${ILOGMR_PYTHON} -m pytest -q -p no:cacheprovider
           ${CMAKE_CURRENT_SOURCE_DIR}/python)
  set_tests_properties(python_bindings_test PROPERTIES TIMEOUT 600 LABELS "core;python"
    ENVIRONMENT "PYTHONPATH=${CMAKE_BINARY_DIR}/python;ILOGMR_PREDICT_DUMP=$<TARGET_FILE:predict_dump>")
  add_test(NAME python_example_test COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/python/example_test.sh)
  set_tests_properties(python_example_test PROPERTIES TIMEOUT 300 LABELS "python"
    ENVIRONMENT "PYTHONPATH=${CMAKE_BINARY_DIR}/python;ILOGMR_PYTHON=${ILOGMR_PYTHON};ILOGMR_SOURCE=${CMAKE_SOURCE_DIR}")
endif()
