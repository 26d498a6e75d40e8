# The paper's experiment (section III): build/bin/ilogmr-experiment orchestrates the sim, the
# controller, the recorder and the teacher as processes over LCM, then evaluates and plots.

# Evaluation metrics (DTW, swept angle, success criteria): no dependency on the rest.
add_library(ilogmr_runner_metrics STATIC metrics.cpp)
add_library(ilogmr::runner_metrics ALIAS ilogmr_runner_metrics)
target_include_directories(ilogmr_runner_metrics PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
ilogmr_target_defaults(ilogmr_runner_metrics)
