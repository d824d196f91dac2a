# The virtual structure and its two virtual leaders. Links only Eigen (and the agent
# library's plain leader types).
add_library(swarm_leader_lib STATIC virtual_structure.cpp)
target_include_directories(swarm_leader_lib PUBLIC ${SWARM_INCLUDE_ROOT})
target_link_libraries(swarm_leader_lib PUBLIC swarm_agent_lib Eigen3::Eigen PRIVATE swarm_warnings)
