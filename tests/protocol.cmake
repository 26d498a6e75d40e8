# Tests of the glue shared by the processes (src/protocol).
ilogmr_add_test(udpm_port_test SOURCES udpm_port_test.cpp LIBS ilogmr::protocol LABELS protocol TIMEOUT 60)
