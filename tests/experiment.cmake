# Tests of the experiment runner (tools/runner): metrics, orchestration, end-to-end.
ilogmr_add_test(metrics_test SOURCES metrics_test.cpp LIBS ilogmr::runner_metrics LABELS experiment TIMEOUT 60)
