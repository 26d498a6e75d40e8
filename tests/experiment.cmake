# Tests of the experiment runner (tools/runner): metrics, orchestration, end-to-end.
ilogmr_add_test(metrics_test SOURCES metrics_test.cpp LIBS ilogmr::runner_metrics LABELS experiment TIMEOUT 60)
ilogmr_add_test(experiment_process_test SOURCES experiment_process_test.cpp LIBS ilogmr::runner LABELS experiment TIMEOUT 60)
# End-to-end over udpm with the four programs (they must be built: tools/test builds everything).
if(TARGET ilogmr-experiment)
  ilogmr_add_script_test(experiment_quick_test experiment_quick_test.sh LABELS experiment TIMEOUT 900)
  ilogmr_add_script_test(experiment_csv_test experiment_csv_test.sh LABELS experiment TIMEOUT 600)
  ilogmr_add_script_test(experiment_scene_scale_test experiment_scene_scale_test.sh LABELS experiment TIMEOUT 600)
endif()
