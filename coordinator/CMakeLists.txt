# Formation shapes and their validation. Links only Eigen.
add_library(swarm_coordinator_lib STATIC formation.cpp swarm_monitor.cpp surveillance_planner.cpp)
target_include_directories(swarm_coordinator_lib PUBLIC ${SWARM_INCLUDE_ROOT})
target_link_libraries(swarm_coordinator_lib PUBLIC swarm_agent_lib Eigen3::Eigen PRIVATE swarm_warnings)

# The process shell: the coordinator daemon and its command line.
add_executable(swarm-coordinator coordinator_main.cpp)
target_link_libraries(swarm-coordinator PRIVATE swarm_shell swarm_recorder nlohmann_json::nlohmann_json swarm_warnings)
