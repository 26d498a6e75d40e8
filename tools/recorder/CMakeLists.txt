# The demonstration recorder: ilogmr::recorder (state stream -> committed demonstrations, testable
# in-process over memq://) and the program ilogmr-recorder (record, list, export, import, delete).
add_library(ilogmr_recorder recorder.cpp task_recorder.cpp)
add_library(ilogmr::recorder ALIAS ilogmr_recorder)
ilogmr_target_defaults(ilogmr_recorder)
target_include_directories(ilogmr_recorder PUBLIC ${PROJECT_SOURCE_DIR}/tools)  # "recorder/recorder.hpp"
target_link_libraries(ilogmr_recorder PUBLIC ilogmr::store ilogmr::protocol ilogmr::lcmtypes Threads::Threads)

add_executable(ilogmr-recorder recorder_main.cpp)
ilogmr_target_defaults(ilogmr-recorder)
target_link_libraries(ilogmr-recorder PRIVATE ilogmr::recorder ilogmr::store ilogmr::cli_app CLI11::CLI11)
