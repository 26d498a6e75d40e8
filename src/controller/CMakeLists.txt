# The controller daemon ilogmr-controller and its library (used in-process by the tests).

# Pieces that depend only on the messages: admission, limits, statistics, boxes, config, RT setup,
# the counting operator new.
add_library(ilogmr_controller_base STATIC
  alloc_counter.cpp
  config.cpp
  exchange.cpp
  limits.cpp
  realtime.cpp
  state_gate.cpp
  tick_stats.cpp)
add_library(ilogmr::controller_base ALIAS ilogmr_controller_base)
ilogmr_target_defaults(ilogmr_controller_base)
target_include_directories(ilogmr_controller_base PUBLIC ${PROJECT_SOURCE_DIR}/src)
target_link_libraries(ilogmr_controller_base PUBLIC ilogmr::protocol ilogmr::cli CLI11::CLI11 Threads::Threads)

add_library(ilogmr_controller STATIC
  control_loop.cpp
  demo_loader.cpp
  io_thread.cpp
  learner.cpp)
add_library(ilogmr::controller ALIAS ilogmr_controller)
ilogmr_target_defaults(ilogmr_controller)
target_link_libraries(ilogmr_controller PUBLIC ilogmr::controller_base ilogmr::core ilogmr::store)

add_executable(ilogmr-controller main.cpp)
ilogmr_target_defaults(ilogmr-controller)
target_link_libraries(ilogmr-controller PRIVATE ilogmr::controller)
install(TARGETS ilogmr-controller RUNTIME DESTINATION bin)

# GCC 12's -fsanitize=vptr misfires in LCM's C++ callback trampoline (lcm-cpp-impl.hpp,
# LCMMHUntypedSubscription::cb_func): the handler gets a wrong pointer and the process aborts,
# even in a ten-line program. Keep the rest of UBSan.
if(ILOGMR_SANITIZE MATCHES "undefined")
  target_compile_options(ilogmr_controller PRIVATE -fno-sanitize=vptr)
  target_compile_options(ilogmr-controller PRIVATE -fno-sanitize=vptr)
endif()
