# ilogmr-rollout: the paper's experiment in one process (teacher paths -> model -> Euler rollout ->
# the experiment's metrics), without the sim or LCM; the tool to compare model options quickly.
add_executable(ilogmr-rollout main.cpp rollout.cpp)
target_link_libraries(ilogmr-rollout PRIVATE ilogmr::core ilogmr::cli ilogmr::teacher ilogmr::runner_metrics
                                             ilogmr::protocol CLI11::CLI11)
ilogmr_target_defaults(ilogmr-rollout)
