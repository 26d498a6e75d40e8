# Tests of the experiment runner (tools/runner): metrics, orchestration, end-to-end.
ilogmr_add_test(metrics_test SOURCES metrics_test.cpp LIBS ilogmr::runner_metrics LABELS experiment TIMEOUT 60)
ilogmr_add_test(experiment_process_test SOURCES experiment_process_test.cpp LIBS ilogmr::runner LABELS experiment TIMEOUT 60)
