# ilogmr::cli: the model's command-line flags, one definition for every program that builds a model.
# parse_exit: one exit code (2) for every usage error.
add_library(ilogmr_cli STATIC model_flags.cpp parse_exit.cpp)
add_library(ilogmr::cli ALIAS ilogmr_cli)
target_include_directories(ilogmr_cli PUBLIC ${PROJECT_SOURCE_DIR}/src)
target_link_libraries(ilogmr_cli PUBLIC ilogmr::core CLI11::CLI11)
ilogmr_target_defaults(ilogmr_cli)
