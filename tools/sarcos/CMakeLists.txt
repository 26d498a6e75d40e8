# ilogmr-sarcos: SARCOS inverse-dynamics benchmark (protocols A, B, C; Python peers via tools/py).
find_package(ZLIB REQUIRED)  # Debian: zlib1g-dev

add_library(ilogmr_sarcos STATIC sarcos_data.cpp sarcos_bench.cpp sarcos_report.cpp)
add_library(ilogmr::sarcos ALIAS ilogmr_sarcos)
target_include_directories(ilogmr_sarcos PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(ilogmr_sarcos PUBLIC ilogmr::core ZLIB::ZLIB)
ilogmr_target_defaults(ilogmr_sarcos)

if(DEFINED ILOGMR_SARCOS_DIR)
  set(_sarcos_dir "${ILOGMR_SARCOS_DIR}")
else()
  set(_sarcos_dir "${CMAKE_SOURCE_DIR}/../shared/data/sarcos")
endif()
add_executable(ilogmr-sarcos main.cpp)
target_link_libraries(ilogmr-sarcos PRIVATE ilogmr_sarcos ilogmr::cli CLI11::CLI11)
target_compile_definitions(ilogmr-sarcos PRIVATE ILOGMR_DEFAULT_SARCOS_DIR="${_sarcos_dir}"
                                                 ILOGMR_DEFAULT_PYTHON="${ILOGMR_PYTHON}"
                                                 ILOGMR_SOURCE_DIR="${CMAKE_SOURCE_DIR}")
ilogmr_target_defaults(ilogmr-sarcos)
