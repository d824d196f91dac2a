# The virtual structure and its two virtual leaders. Links only Eigen (and the agent
# library's plain leader types).
add_library(swarm_leader_lib STATIC virtual_structure.cpp epoch_schedule.cpp)
target_include_directories(swarm_leader_lib PUBLIC ${SWARM_INCLUDE_ROOT})
target_link_libraries(swarm_leader_lib PUBLIC swarm_agent_lib Eigen3::Eigen PRIVATE swarm_warnings)

# The process shell: publishes the virtual leaders.
add_executable(swarm-leader leader_main.cpp)
target_link_libraries(swarm-leader PRIVATE swarm_shell swarm_warnings)
