# Tests of the measurement tools: tools/bench-peers (ilogmr against the Python local GMR) and
# tools/bench-compare (its arguments only: building another commit takes minutes). They check
# that the tools run and print well-formed, finite fields, never a timing.
set(_bench_env "ILOGMR_BIN=${CMAKE_BINARY_DIR}/bin;ILOGMR_PYTHON=${ILOGMR_PYTHON}")
set(_num "[0-9][0-9.e+-]*")
# bench_peers_smoke: both cases at their own M (arm 3, sarcos44k 2) through the Python
# reimplementation of the same algorithm; the predictions must agree within 1e-9 relative, and the
# floor of the counted work at the GEMM's rate is printed.
add_test(NAME bench_peers_smoke COMMAND ${CMAKE_SOURCE_DIR}/tools/bench-peers --queries 5)
set_tests_properties(bench_peers_smoke PROPERTIES LABELS "core;script" TIMEOUT 300 ENVIRONMENT "${_bench_env}"
  PASS_REGULAR_EXPRESSION "peers case=arm M=3 N=200 em_cap=${_num} warm_start=off queries=5 python_p50_us=${_num} ilogmr_p50_us=${_num} ratio=${_num} max_rel_diff=${_num} median_rel_diff=${_num} equal_1e-9=yes flops_per_call=${_num} gemm_gflops=${_num} floor_us=${_num} ceiling_ratio=${_num}\npeers case=sarcos44k M=2 N=200 em_cap=${_num} warm_start=off queries=5 python_p50_us=${_num} ilogmr_p50_us=${_num} ratio=${_num} max_rel_diff=${_num} median_rel_diff=${_num} equal_1e-9=yes flops_per_call=${_num} gemm_gflops=${_num} floor_us=${_num} ceiling_ratio=${_num}\n")
add_test(NAME bench_compare_help COMMAND ${CMAKE_SOURCE_DIR}/tools/bench-compare --help)
set_tests_properties(bench_compare_help PROPERTIES LABELS "core;script" TIMEOUT 30
  PASS_REGULAR_EXPRESSION "tools/bench-compare \\[options\\] REV \\[-- ilogmr-bench args\\]")
# An unknown revision: exit status 2 and a message naming it, before any build.
add_test(NAME bench_compare_bad_rev COMMAND bash -c
  "out=$(${CMAKE_SOURCE_DIR}/tools/bench-compare no-such-rev-xyz 2>&1); rc=$?; echo \"$out\"; [[ $rc == 2 && $out == *\"unknown revision 'no-such-rev-xyz'\"* ]]")
set_tests_properties(bench_compare_bad_rev PROPERTIES LABELS "core;script" TIMEOUT 30)
# ilogmr-bench --jitter-reps: the machine's tail on identical work; the line is well formed and its
# order statistics are ordered (p50 <= p99 <= max, max_over_p99 = max / p99 >= 1), no case runs.
add_test(NAME bench_jitter_smoke COMMAND bash -c
  "out=$(${CMAKE_BINARY_DIR}/bin/ilogmr-bench --cpu-time --case none --reference-reps 2 --jitter-reps 300 2>/dev/null) || exit 1; echo \"$out\"; [[ $out != *case=* ]] || exit 1; line=$(grep '^reference jitter gemm96 reps=300 ' <<<\"$out\") || exit 1; awk '{for (i = 4; i <= NF; ++i) {split($i, kv, \"=\"); v[kv[1]] = kv[2]}; r = v[\"max_us\"] / v[\"p99_us\"]; d = v[\"max_over_p99\"] - r; if (d < 0) d = -d; exit !(v[\"p50_us\"] > 0 && v[\"p50_us\"] <= v[\"p99_us\"] && v[\"p99_us\"] <= v[\"max_us\"] && v[\"max_over_p99\"] >= 1 && d <= 0.006 + 0.002 * r)}' <<<\"$line\"")
set_tests_properties(bench_jitter_smoke PROPERTIES LABELS "core;script" TIMEOUT 60)
