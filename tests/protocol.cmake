# Tests of the glue shared by the processes (src/protocol).
ilogmr_add_test(udpm_port_test SOURCES udpm_port_test.cpp LIBS ilogmr::protocol LABELS protocol TIMEOUT 60)
ilogmr_add_test(task_space_test SOURCES task_space_test.cpp LIBS ilogmr::task_space ilogmr::protocol nlohmann_json::nlohmann_json LABELS protocol TIMEOUT 60)
