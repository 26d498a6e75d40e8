# Simulator tests (label: sim).
ilogmr_add_test(arm_kinematics_test SOURCES arm_kinematics_test.cpp LIBS ilogmr::sim LABELS sim TIMEOUT 120)
ilogmr_add_test(arm_sim_test SOURCES arm_sim_test.cpp LIBS ilogmr::sim LABELS sim TIMEOUT 120)
ilogmr_add_test(sim_node_test SOURCES sim_node_test.cpp LIBS ilogmr::sim LABELS sim TIMEOUT 120)
ilogmr_add_script_test(sim_cli_test sim_cli_test.sh LABELS sim TIMEOUT 120)
ilogmr_add_script_test(sim_udpm_lockstep_test sim_udpm_lockstep_test.sh LABELS sim TIMEOUT 120)
ilogmr_add_test(hand3d_sim_test SOURCES hand3d_sim_test.cpp LIBS ilogmr::sim3d LABELS sim TIMEOUT 60)
ilogmr_add_script_test(task_space_runner_test task_space_runner_test.sh LABELS sim TIMEOUT 300)
