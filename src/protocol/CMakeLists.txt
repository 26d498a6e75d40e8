# Header-only glue shared by the processes: channel names, the scene, the 8-D state, LCM codec.
add_library(ilogmr_protocol INTERFACE)
add_library(ilogmr::protocol ALIAS ilogmr_protocol)
# arm_features.hpp builds an ilogmr::Options inline (arm::model_options()): the core's public
# headers, no link to the core.
target_include_directories(ilogmr_protocol INTERFACE ${PROJECT_SOURCE_DIR}/src ${PROJECT_SOURCE_DIR}/src/ilogmr/include)
target_link_libraries(ilogmr_protocol INTERFACE ilogmr::lcmtypes)
