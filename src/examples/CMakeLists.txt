# Short numbered examples of the core library.
add_executable(ilogmr_example_synthetic 01_synthetic.cpp)
set_target_properties(ilogmr_example_synthetic PROPERTIES OUTPUT_NAME ilogmr-example-synthetic)
target_link_libraries(ilogmr_example_synthetic PRIVATE ilogmr::core)
ilogmr_target_defaults(ilogmr_example_synthetic)

# The paper's experiment in one process (teacher paths -> model -> Euler rollout -> metrics).
# ilogmr::teacher and ilogmr::runner_metrics are defined later (tools/), resolved at generate time.
if(NOT ILOGMR_NO_TOOLS)
  add_executable(ilogmr_example_rollout 02_rollout.cpp)
  set_target_properties(ilogmr_example_rollout PROPERTIES OUTPUT_NAME ilogmr-example-rollout)
  target_link_libraries(ilogmr_example_rollout PRIVATE ilogmr::core ilogmr::teacher ilogmr::runner_metrics
                                                       ilogmr::protocol CLI11::CLI11)
  ilogmr_target_defaults(ilogmr_example_rollout)
endif()
