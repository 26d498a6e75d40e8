# Tests of the controller daemon (src/controller), label: controller. Threaded ones also carry
# "threads" (run under TSan by tools/sanitize); the daemon's real-time runs carry "timing" (their tick
# times are printed, not asserted; tools/bench-daemon reports them).
ilogmr_add_test(controller_boxes_test SOURCES controller_boxes_test.cpp
                LIBS ilogmr::controller_base LABELS "controller;threads" TIMEOUT 60)
ilogmr_add_test(controller_state_gate_test SOURCES controller_state_gate_test.cpp
                LIBS ilogmr::controller_base LABELS controller TIMEOUT 60)
ilogmr_add_test(controller_limits_test SOURCES controller_limits_test.cpp
                LIBS ilogmr::controller_base LABELS controller TIMEOUT 60)
ilogmr_add_test(controller_config_test SOURCES controller_config_test.cpp
                LIBS ilogmr::controller_base LABELS controller TIMEOUT 60)
ilogmr_add_test(controller_tick_stats_test SOURCES controller_tick_stats_test.cpp
                LIBS ilogmr::controller_base LABELS controller TIMEOUT 60)
ilogmr_add_test(controller_alloc_test SOURCES controller_alloc_test.cpp
                LIBS ilogmr::counting_malloc LABELS controller TIMEOUT 60)

ilogmr_add_test(controller_learner_test SOURCES controller_learner_test.cpp
                LIBS ilogmr::controller LABELS "controller;threads" TIMEOUT 120)
ilogmr_add_test(controller_loop_test SOURCES controller_loop_test.cpp
                LIBS ilogmr::controller ilogmr::counting_malloc LABELS "controller;threads" TIMEOUT 180)
# The daemon as a separate process: signals, store errors, allocation guard; its rate loop.
ilogmr_add_test(controller_task_space_test SOURCES controller_task_space_test.cpp
                LIBS ilogmr::controller ilogmr::counting_malloc LABELS "controller;threads" TIMEOUT 120)
ilogmr_add_test(controller_daemon_test SOURCES controller_daemon_test.cpp
                LIBS ilogmr::controller LABELS controller TIMEOUT 300)
add_dependencies(controller_daemon_test ilogmr-controller)
ilogmr_add_test(controller_rate_test SOURCES controller_rate_test.cpp
                LIBS ilogmr::controller LABELS "controller;timing" TIMEOUT 600)
add_dependencies(controller_rate_test ilogmr-controller ilogmr-sim)
ilogmr_add_test(controller_sim_test SOURCES controller_sim_test.cpp
                LIBS ilogmr::controller ilogmr::sim ilogmr::counting_malloc LABELS "controller;threads" TIMEOUT 180)
ilogmr_add_test(controller_replay_test SOURCES controller_replay_test.cpp
                LIBS ilogmr::controller ilogmr::sim LABELS "controller;threads" TIMEOUT 180)

# Under TSan (ILOGMR_SANITIZE=thread), LCM's GLib-futex hand-over between threads is invisible to
# the sanitizer; suppress reports inside LCM/GLib only (tests/controller_tsan.supp).
if(ILOGMR_SANITIZE MATCHES "thread")
  foreach(t controller_boxes_test controller_learner_test controller_loop_test controller_sim_test
            controller_replay_test controller_daemon_test)
    set_property(TEST ${t} APPEND PROPERTY ENVIRONMENT
      "TSAN_OPTIONS=halt_on_error=1:second_deadlock_stack=1:suppressions=${CMAKE_CURRENT_SOURCE_DIR}/controller_tsan.supp")
  endforeach()
endif()

# GCC's -fsanitize=vptr misfires in LCM's C++ callback trampoline (see src/controller/CMakeLists.txt).
if(ILOGMR_SANITIZE MATCHES "undefined")
  foreach(t controller_loop_test controller_sim_test controller_replay_test controller_daemon_test
            controller_rate_test)
    target_compile_options(${t} PRIVATE -fno-sanitize=vptr)
  endforeach()
endif()
