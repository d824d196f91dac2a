# Formation shapes and their validation. Links only Eigen.
add_library(swarm_coordinator_lib STATIC formation.cpp)
target_include_directories(swarm_coordinator_lib PUBLIC ${SWARM_INCLUDE_ROOT})
target_link_libraries(swarm_coordinator_lib PUBLIC swarm_agent_lib Eigen3::Eigen PRIVATE swarm_warnings)
