# Programs around the controller: recorder, teacher, experiment runner, in-process rollout, SARCOS
# benchmark, fuzzers.
add_subdirectory(recorder)
add_subdirectory(teacher)
add_subdirectory(runner)
add_subdirectory(rollout)
add_subdirectory(sarcos)
add_subdirectory(fuzz)
