# Header-only glue shared by the processes: channel names, the scene, the 8-D state, LCM codec.
add_library(ilogmr_protocol INTERFACE)
add_library(ilogmr::protocol ALIAS ilogmr_protocol)
target_include_directories(ilogmr_protocol INTERFACE ${PROJECT_SOURCE_DIR}/src)
target_link_libraries(ilogmr_protocol INTERFACE ilogmr::lcmtypes)
