# The paper's experiment (section III): build/bin/ilogmr-experiment orchestrates the sim, the
# controller, the recorder and the teacher as processes over LCM, then evaluates and plots.

# Evaluation metrics (DTW, swept angle, success criteria): no dependency on the rest.
add_library(ilogmr_runner_metrics STATIC metrics.cpp)
add_library(ilogmr::runner_metrics ALIAS ilogmr_runner_metrics)
target_include_directories(ilogmr_runner_metrics PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
ilogmr_target_defaults(ilogmr_runner_metrics)

# Children, bus and writers (used by the orchestrator and its tests).
add_library(ilogmr_runner STATIC process.cpp results.cpp analysis.cpp report.cpp)
add_library(ilogmr::runner ALIAS ilogmr_runner)
target_include_directories(ilogmr_runner PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(ilogmr_runner PUBLIC ilogmr::runner_metrics nlohmann_json::nlohmann_json)
ilogmr_target_defaults(ilogmr_runner)

# The LCM side: the bus the orchestrator listens on, the pipelines of programs, their ports.
add_library(ilogmr_runner_lcm STATIC pipeline.cpp bus.cpp)
add_library(ilogmr::runner_lcm ALIAS ilogmr_runner_lcm)
ilogmr_target_defaults(ilogmr_runner_lcm)
target_link_libraries(ilogmr_runner_lcm PUBLIC ilogmr::runner ilogmr::protocol ilogmr::lcmtypes Threads::Threads)
add_executable(ilogmr-experiment main.cpp experiment.cpp)
ilogmr_target_defaults(ilogmr-experiment)
target_link_libraries(ilogmr-experiment PRIVATE ilogmr::runner_lcm ilogmr::store ilogmr::cli_app CLI11::CLI11 Threads::Threads)
# Debian's LCM 1.3.1 decodes doubles through an int64_t* (lcm_coretypes.h): without this, GCC -O2
# may read a decoded double before it is written.
target_compile_options(ilogmr_runner_lcm PRIVATE -fno-strict-aliasing)
target_compile_options(ilogmr-experiment PRIVATE -fno-strict-aliasing)
target_compile_definitions(ilogmr-experiment PRIVATE ILOGMR_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
                                                     ILOGMR_DEFAULT_PYTHON="${ILOGMR_PYTHON}")
