# The installed CMake package (ilogmr::core): install into a temporary prefix, build a consumer
# project against it with find_package(ilogmr CONFIG REQUIRED), run it.
add_test(NAME package_consumer_test COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/package_consumer_test.sh)
set_tests_properties(package_consumer_test PROPERTIES TIMEOUT 300 LABELS "core;package"
  ENVIRONMENT "ILOGMR_BUILD=${CMAKE_BINARY_DIR};ILOGMR_SOURCE=${CMAKE_SOURCE_DIR};CXX_COMPILER=${CMAKE_CXX_COMPILER};ILOGMR_SANITIZE=${ILOGMR_SANITIZE}")
