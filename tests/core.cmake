# Tests of the ILO-GMR core library (src/ilogmr).
foreach(t options standardizer neighbor_index kernels gmm gmr local_model demonstrations model)
  ilogmr_add_test(${t}_test SOURCES ${t}_test.cpp LIBS ilogmr::core LABELS core TIMEOUT 120)
endforeach()
ilogmr_add_test(model_alloc_test SOURCES model_alloc_test.cpp LIBS ilogmr::core ilogmr::counting_malloc
                LABELS core TIMEOUT 120)
add_test(NAME example_synthetic COMMAND $<TARGET_FILE:ilogmr_example_synthetic>)
set_tests_properties(example_synthetic PROPERTIES LABELS core TIMEOUT 60)
add_test(NAME bench_smoke COMMAND $<TARGET_FILE:ilogmr_bench> --calls 200 --warmup 20)
set_tests_properties(bench_smoke PROPERTIES LABELS core TIMEOUT 120
  PASS_REGULAR_EXPRESSION "reference gemm256 gflops=[0-9.]+ p50_gflops=[0-9.]+ reps=[0-9]+\n(.|\n)*case=arm p50_us=[0-9.]+ p99_us=[0-9.]+ max_us=[0-9.]+ allocs_per_call=0 flops_per_call=[0-9]+ gflops=[0-9.]+ efficiency=[0-9.]+\n(.|\n)*case=sarcos44k p50_us=[0-9.]+ p99_us=[0-9.]+ max_us=[0-9.]+ allocs_per_call=0 flops_per_call=[0-9]+ gflops=[0-9.]+ efficiency=[0-9.]+\n")
