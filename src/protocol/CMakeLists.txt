# Header-only glue shared by the processes: channel names, the scene, the 8-D state, LCM codec.
add_library(ilogmr_protocol INTERFACE)
add_library(ilogmr::protocol ALIAS ilogmr_protocol)
# arm_features.hpp builds an ilogmr::Options inline (arm::model_options()): the core's public
# headers, no link to the core.
target_include_directories(ilogmr_protocol INTERFACE ${PROJECT_SOURCE_DIR}/src ${PROJECT_SOURCE_DIR}/src/ilogmr/include)
target_link_libraries(ilogmr_protocol INTERFACE ilogmr::lcmtypes)

# The task space declared in configuration (task_space.hpp; shipped spaces in task_spaces/).
add_library(ilogmr_task_space STATIC task_space.cpp)
add_library(ilogmr::task_space ALIAS ilogmr_task_space)
target_include_directories(ilogmr_task_space PUBLIC ${PROJECT_SOURCE_DIR}/src ${PROJECT_SOURCE_DIR}/src/ilogmr/include)
target_link_libraries(ilogmr_task_space PRIVATE nlohmann_json::nlohmann_json PUBLIC Eigen3::Eigen)
target_compile_definitions(ilogmr_task_space PUBLIC ILOGMR_TASK_SPACES_DIR="${CMAKE_CURRENT_SOURCE_DIR}/task_spaces")
