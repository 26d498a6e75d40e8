# Short numbered examples of the core library, each showing one thing.
add_executable(ilogmr_example_synthetic 01_synthetic.cpp)
set_target_properties(ilogmr_example_synthetic PROPERTIES OUTPUT_NAME ilogmr-example-synthetic)
target_link_libraries(ilogmr_example_synthetic PRIVATE ilogmr::core ilogmr::protocol)
ilogmr_target_defaults(ilogmr_example_synthetic)
