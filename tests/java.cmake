# The LCM Java types (lcmtypes/, built when a JDK and an lcm.jar are present): the jar decodes a
# logged message as lcm-spy would (the class found by fingerprint on the class path).
if(TARGET ilogmr_lcmtypes_java)
  add_test(NAME lcm_java_test COMMAND ${ILOGMR_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/java/lcm_java_test.py)
  set_tests_properties(lcm_java_test PROPERTIES TIMEOUT 120 LABELS "protocol;java"
    ENVIRONMENT "PYTHONPATH=${ILOGMR_LCM_PYTHONPATH};ILOGMR_SOURCE=${CMAKE_SOURCE_DIR};ILOGMR_LCM_JAR=${ILOGMR_LCM_JAR};ILOGMR_LCM_TYPES_JAR=${ILOGMR_LCM_TYPES_JAR}")
endif()
