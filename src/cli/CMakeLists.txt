# ilogmr::cli_app: what every program does with its command line (--version from the project
# version, exit 2 on every usage error: app.hpp, parse_exit.hpp); needs CLI11 only.
add_library(ilogmr_cli_app STATIC app.cpp parse_exit.cpp)
add_library(ilogmr::cli_app ALIAS ilogmr_cli_app)
target_include_directories(ilogmr_cli_app PUBLIC ${PROJECT_SOURCE_DIR}/src)
target_link_libraries(ilogmr_cli_app PUBLIC CLI11::CLI11)
target_compile_definitions(ilogmr_cli_app PRIVATE ILOGMR_VERSION="${PROJECT_VERSION}")
ilogmr_target_defaults(ilogmr_cli_app)

# ilogmr::cli: the model's command-line flags, one definition for every program that builds a model.
add_library(ilogmr_cli STATIC model_flags.cpp)
add_library(ilogmr::cli ALIAS ilogmr_cli)
target_include_directories(ilogmr_cli PUBLIC ${PROJECT_SOURCE_DIR}/src)
target_link_libraries(ilogmr_cli PUBLIC ilogmr::core ilogmr::cli_app CLI11::CLI11)
ilogmr_target_defaults(ilogmr_cli)
