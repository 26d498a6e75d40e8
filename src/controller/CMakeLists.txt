# The controller daemon ilogmr-controller and its library (used in-process by the tests).

# The allocation counter (alloc_counter.hpp): its interface, which the controller library uses to
# mark ticks and read the counts...
add_library(ilogmr_alloc_counter STATIC alloc_counter.cpp)
add_library(ilogmr::alloc_counter ALIAS ilogmr_alloc_counter)
ilogmr_target_defaults(ilogmr_alloc_counter)
target_include_directories(ilogmr_alloc_counter PUBLIC ${PROJECT_SOURCE_DIR}/src)
# ... and the counting allocator, linked directly into the executables that count (ilogmr-controller,
# ilogmr-bench, the allocation tests), never into a library.
add_library(ilogmr_counting_malloc OBJECT counting_malloc.cpp)
add_library(ilogmr::counting_malloc ALIAS ilogmr_counting_malloc)
ilogmr_target_defaults(ilogmr_counting_malloc)
target_link_libraries(ilogmr_counting_malloc PUBLIC ilogmr::alloc_counter)

# Pieces that depend only on the messages: admission, limits, statistics, boxes, config, RT setup.
add_library(ilogmr_controller_base STATIC
  config.cpp
  exchange.cpp
  limits.cpp
  realtime.cpp
  state_gate.cpp
  stop_signals.cpp
  tick_stats.cpp)
add_library(ilogmr::controller_base ALIAS ilogmr_controller_base)
ilogmr_target_defaults(ilogmr_controller_base)
target_include_directories(ilogmr_controller_base PUBLIC ${PROJECT_SOURCE_DIR}/src)
target_link_libraries(ilogmr_controller_base PUBLIC ilogmr::protocol ilogmr::task_space ilogmr::cli CLI11::CLI11 Threads::Threads)

add_library(ilogmr_controller STATIC
  control_loop.cpp
  demo_loader.cpp
  io_thread.cpp
  learner.cpp)
add_library(ilogmr::controller ALIAS ilogmr_controller)
ilogmr_target_defaults(ilogmr_controller)
target_link_libraries(ilogmr_controller PUBLIC ilogmr::controller_base ilogmr::core ilogmr::store ilogmr::alloc_counter)

add_executable(ilogmr-controller main.cpp)
ilogmr_target_defaults(ilogmr-controller)
target_link_libraries(ilogmr-controller PRIVATE ilogmr::controller ilogmr::counting_malloc)
install(TARGETS ilogmr-controller RUNTIME DESTINATION bin)

# GCC 12's -fsanitize=vptr misfires in LCM's C++ callback trampoline (lcm-cpp-impl.hpp,
# LCMMHUntypedSubscription::cb_func): the handler gets a wrong pointer and the process aborts,
# even in a ten-line program. Keep the rest of UBSan.
if(ILOGMR_SANITIZE MATCHES "undefined")
  target_compile_options(ilogmr_controller PRIVATE -fno-sanitize=vptr)
  target_compile_options(ilogmr-controller PRIVATE -fno-sanitize=vptr)
endif()
