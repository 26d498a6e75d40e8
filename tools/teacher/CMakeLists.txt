# The scripted demonstrator: task path generators (ilogmr::teacher, reused by the experiment)
# and the program ilogmr-teacher that drives the arm over LCM.
add_library(ilogmr_teacher tasks.cpp style_b.cpp)
add_library(ilogmr::teacher ALIAS ilogmr_teacher)
ilogmr_target_defaults(ilogmr_teacher)
target_include_directories(ilogmr_teacher PUBLIC ${PROJECT_SOURCE_DIR}/tools)  # "teacher/tasks.hpp"
target_link_libraries(ilogmr_teacher PUBLIC ilogmr::protocol)

add_executable(ilogmr-teacher teacher_main.cpp)
ilogmr_target_defaults(ilogmr-teacher)
target_link_libraries(ilogmr-teacher PRIVATE ilogmr::teacher ilogmr::store ilogmr::protocol ilogmr::cli_app CLI11::CLI11 Threads::Threads)
