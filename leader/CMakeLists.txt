# leader/structure/: the virtual structure, its two virtual leaders and the formation epoch
# schedule. Layer 0: Eigen and the agent's plain leader types.
add_library(swarm_leader_structure STATIC structure/virtual_structure.cpp structure/epoch_schedule.cpp)
target_include_directories(swarm_leader_structure PUBLIC ${SWARM_INCLUDE_ROOT})
target_link_libraries(swarm_leader_structure PUBLIC swarm_agent_control Eigen3::Eigen PRIVATE swarm_warnings)

# leader/process/: the process shell that publishes the virtual leaders (layer 3).
add_executable(swarm-leader process/leader_main.cpp)
target_link_libraries(swarm-leader PRIVATE swarm_shell swarm_signals swarm_qos swarm_requests swarm_wire
  swarm_leader_checkpoint swarm_warnings)

# leader/checkpoint/: the leader's checkpoint file (JSON, validated on read); no DDS, so
# tested without a domain (layer 1, over the structure).
add_library(swarm_leader_checkpoint STATIC checkpoint/leader_checkpoint.cpp)
target_include_directories(swarm_leader_checkpoint PUBLIC ${SWARM_INCLUDE_ROOT})
target_link_libraries(swarm_leader_checkpoint PUBLIC swarm_leader_structure
  PRIVATE nlohmann_json::nlohmann_json swarm_warnings)
