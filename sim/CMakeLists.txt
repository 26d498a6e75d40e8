# sim/: the Box2D arm model (ilogmr::sim), the simulator process build/bin/ilogmr-sim and its
# lockstep benchmark build/bin/ilogmr-sim-bench.
add_library(ilogmr_sim_lib STATIC arm_kinematics.cpp arm_sim.cpp sim_node.cpp)
add_library(ilogmr::sim ALIAS ilogmr_sim_lib)
ilogmr_target_defaults(ilogmr_sim_lib)
target_include_directories(ilogmr_sim_lib PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(ilogmr_sim_lib PUBLIC ilogmr::protocol ilogmr::lcmtypes PRIVATE box2d::box2d)

add_executable(ilogmr-sim main.cpp)
ilogmr_target_defaults(ilogmr-sim)
target_link_libraries(ilogmr-sim PRIVATE ilogmr::sim ilogmr::cli_app CLI11::CLI11)

add_executable(ilogmr-sim-bench sim_bench.cpp)
ilogmr_target_defaults(ilogmr-sim-bench)
target_link_libraries(ilogmr-sim-bench PRIVATE ilogmr::sim ilogmr::cli_app CLI11::CLI11 Threads::Threads)

# The 3-D kinematic hand of the task-space example (issue 16): ilogmr::sim3d and build/bin/ilogmr-sim3d.
add_library(ilogmr_sim3d_lib STATIC hand3d_sim.cpp)
add_library(ilogmr::sim3d ALIAS ilogmr_sim3d_lib)
ilogmr_target_defaults(ilogmr_sim3d_lib)
target_include_directories(ilogmr_sim3d_lib PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(ilogmr_sim3d_lib PUBLIC ilogmr::protocol)

add_executable(ilogmr-sim3d sim3d_main.cpp)
ilogmr_target_defaults(ilogmr-sim3d)
target_link_libraries(ilogmr-sim3d PRIVATE ilogmr::sim3d ilogmr::task_space ilogmr::lcmtypes ilogmr::cli_app CLI11::CLI11)
install(TARGETS ilogmr-sim3d RUNTIME DESTINATION bin)
