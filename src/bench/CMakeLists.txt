# ilogmr-bench: predict() latency for the paper's arm configuration and a SARCOS-sized set, and its
# heap allocations per call (the counting allocator of src/controller/alloc_counter.hpp).
add_executable(ilogmr_bench main.cpp)
set_target_properties(ilogmr_bench PROPERTIES OUTPUT_NAME ilogmr-bench)
target_link_libraries(ilogmr_bench PRIVATE ilogmr::core ilogmr::counting_malloc ilogmr::cli_app CLI11::CLI11)
ilogmr_target_defaults(ilogmr_bench)
