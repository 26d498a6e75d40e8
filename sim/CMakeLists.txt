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
