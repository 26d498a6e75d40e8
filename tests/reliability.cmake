# Reliability tests (label: reliability): fuzz corpus replays, fault-injection scripts with
# separate processes, limits, soak. The long runs (libFuzzer, 1 h soak) are tools/fuzz-run and
# tools/soak; tools/sanitize runs everything here except the "soak" label under ASan+UBSan.

# Fuzz targets replayed on their seeds plus seeded mutations (any compiler; fast).
add_test(NAME fuzz_seeds COMMAND $<TARGET_FILE:ilogmr-fuzz-seeds> ${CMAKE_BINARY_DIR}/fuzz-seeds)
set_tests_properties(fuzz_seeds PROPERTIES FIXTURES_SETUP fuzz_seeds LABELS "reliability;corpus" TIMEOUT 60)
# name -> mutations replayed
set(_replays demo_csv 50000 controller_state 50000 controller_sample 50000 controller_limits 100000
             controller_io 5000 recorder 3000)
# Targets with committed text seeds (tools/fuzz/corpus/<name>); the others replay the binary seeds
# that ilogmr-fuzz-seeds generates.
set(_committed_corpora demo_csv)
while(_replays)
  list(POP_FRONT _replays name count)
  if(name IN_LIST _committed_corpora)
    set(dirs ${PROJECT_SOURCE_DIR}/tools/fuzz/corpus/${name})
  else()
    set(dirs ${CMAKE_BINARY_DIR}/fuzz-seeds/${name})
  endif()
  add_test(NAME fuzz_replay_${name} COMMAND $<TARGET_FILE:fuzz_${name}_replay> --mutate ${count} ${dirs})
  # The harnesses that run threads (controller, recorder) also run in the TSan pass.
  set(labels "reliability;corpus")
  if(name STREQUAL "controller_io" OR name STREQUAL "recorder")
    list(APPEND labels threads)
  endif()
  set_tests_properties(fuzz_replay_${name} PROPERTIES FIXTURES_REQUIRED fuzz_seeds
                       LABELS "${labels}" TIMEOUT 300)
endwhile()

# Fault injection with separate processes over udpm (each script on its own port).
ilogmr_add_script_test(fault_store_corrupt fault_store_corrupt.sh LABELS reliability TIMEOUT 300)
ilogmr_add_script_test(fault_recorder_kill fault_recorder_kill.sh LABELS reliability TIMEOUT 300)
ilogmr_add_script_test(fault_controller_restart fault_controller_restart.sh LABELS reliability TIMEOUT 300)
ilogmr_add_script_test(fault_sim_restart fault_sim_restart.sh LABELS reliability TIMEOUT 300)
ilogmr_add_script_test(fault_message_faults fault_message_faults.sh LABELS reliability TIMEOUT 300)
ilogmr_add_script_test(fault_disk_full fault_disk_full.sh LABELS reliability TIMEOUT 300)
ilogmr_add_script_test(fault_limits fault_limits.sh LABELS reliability TIMEOUT 300)
ilogmr_add_script_test(fault_security fault_security.sh LABELS reliability TIMEOUT 300)
ilogmr_add_script_test(fault_port_in_use fault_port_in_use.sh LABELS reliability TIMEOUT 120)
# Issue 13, items 4, 7, 8, 10, 11, 11b: stopping signals with stderr closed, a store beyond the
# capacity and a long load, a store on a read-only mount, usage errors, ttl warning, a missing store.
ilogmr_add_script_test(fault_signals fault_signals.sh LABELS reliability TIMEOUT 300)
ilogmr_add_script_test(fault_store_load fault_store_load.sh LABELS reliability TIMEOUT 600)
ilogmr_add_script_test(fault_store_readonly fault_store_readonly.sh LABELS reliability TIMEOUT 300)
ilogmr_add_script_test(fault_usage fault_usage.sh LABELS reliability TIMEOUT 300)
# Lockstep bit-identical under stress-ng (pauses longer than the watchdog keep the model's memory).
ilogmr_add_script_test(fault_lockstep_load fault_lockstep_load.sh LABELS reliability TIMEOUT 300)
# States whose clock goes back or is negative, and seq/clock leaps: refused, counted, never answered.
ilogmr_add_script_test(fault_state_time fault_state_time.sh LABELS reliability TIMEOUT 300)
# Issue 13, items 1, 3, 5, 6: strangers' samples, poisoned samples, a BEGIN without END, two controllers.
ilogmr_add_script_test(fault_strangers fault_strangers.sh LABELS reliability TIMEOUT 300)
ilogmr_add_script_test(fault_teach_timeout fault_teach_timeout.sh LABELS reliability TIMEOUT 300)
ilogmr_add_script_test(fault_two_controllers fault_two_controllers.sh LABELS reliability TIMEOUT 300)
# Issue 13, item 15: a flood of garbage on the state and sample channels with the machine busy.
# "timing": its check that the tick holds its rate under the flood presumes a tick that fits the
# period, which a sanitized build's does not at N = 500 (67 commands/s of 100 under ASan), so
# tools/sanitize leaves it out like the other timing tests.
ilogmr_add_script_test(fault_flood fault_flood.sh LABELS reliability timing TIMEOUT 300)
# These two load every core on purpose (stress-ng; a flood with real-time threads): nothing else runs
# beside them, or the other tests would be judged on a machine they did not ask for.
set_tests_properties(fault_lockstep_load fault_flood PROPERTIES RUN_SERIAL TRUE)
# Issue 13, item 1: a stored 1e300 sample left out and counted; a failing prediction in the status.
ilogmr_add_script_test(fault_poison_sample fault_poison_sample.sh LABELS reliability TIMEOUT 300)
# Issue 13, item 14: simulator and controller in two network namespaces (veth, ttl=1) with loss,
# delay, reordering and a 200 ms outage (netem, or tools/lib/lcm-netem without sch_netem).
ilogmr_add_script_test(fault_netem fault_netem.sh LABELS reliability TIMEOUT 300)

# Soak: controller + sim at 100 Hz in real time, 60 s; memory flat, every tick answered, the overrun
# trend printed (tools/soak --seconds 3600 --rt --strict is the 1 h run, which asserts the trend too).
ilogmr_add_script_test(soak_60s ../tools/soak LABELS "reliability;soak" TIMEOUT 300)
