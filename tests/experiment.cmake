# Tests of the experiment runner (tools/runner): metrics, orchestration, end-to-end.
ilogmr_add_test(metrics_test SOURCES metrics_test.cpp LIBS ilogmr::runner_metrics LABELS experiment TIMEOUT 60)
ilogmr_add_test(experiment_process_test SOURCES experiment_process_test.cpp LIBS ilogmr::runner LABELS experiment TIMEOUT 60)
ilogmr_add_test(experiment_report_test SOURCES experiment_report_test.cpp LIBS ilogmr::runner LABELS experiment TIMEOUT 60)
ilogmr_add_test(experiment_bus_test SOURCES experiment_bus_test.cpp LIBS ilogmr::runner_lcm LABELS experiment TIMEOUT 60)
# End-to-end over udpm with the four programs (they must be built: tools/test builds everything).
# Each takes 10-30 s in a release build and 160-250 s under ASan on the 2-core development machine
# (a slower machine of this kind takes up to twice that): the timeouts are margins, so that a hang
# fails within minutes rather than eating the whole CI budget.
ilogmr_add_script_test(experiment_quick_test experiment_quick_test.sh LABELS experiment TIMEOUT 900)
ilogmr_add_script_test(experiment_csv_test experiment_csv_test.sh LABELS experiment TIMEOUT 300)
ilogmr_add_script_test(experiment_third_style_test experiment_third_style_test.sh LABELS experiment TIMEOUT 900)
ilogmr_add_script_test(experiment_scene_scale_test experiment_scene_scale_test.sh LABELS experiment TIMEOUT 900)
