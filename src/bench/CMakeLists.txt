# The malloc-family replacement that counts a thread's heap allocations; linked into the
# executables that prove the hot path allocates nothing (ilogmr-bench, the core allocation test).
add_library(ilogmr_alloc_count OBJECT alloc_count.cpp)
add_library(ilogmr::alloc_count ALIAS ilogmr_alloc_count)
target_include_directories(ilogmr_alloc_count PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
ilogmr_target_defaults(ilogmr_alloc_count)

# ilogmr-bench: predict() latency for the paper's arm configuration and a SARCOS-sized set.
add_executable(ilogmr_bench main.cpp)
set_target_properties(ilogmr_bench PROPERTIES OUTPUT_NAME ilogmr-bench)
target_link_libraries(ilogmr_bench PRIVATE ilogmr::core ilogmr::alloc_count CLI11::CLI11)
ilogmr_target_defaults(ilogmr_bench)
