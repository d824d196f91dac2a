# coordinator/plan/: formation shapes, the surveillance planner and the swarm monitor.
# Layer 0: Eigen only.
add_library(swarm_coordinator_plan STATIC plan/formation.cpp plan/swarm_monitor.cpp plan/surveillance_planner.cpp)
target_include_directories(swarm_coordinator_plan PUBLIC ${SWARM_INCLUDE_ROOT})
target_link_libraries(swarm_coordinator_plan PUBLIC swarm_agent_control Eigen3::Eigen PRIVATE swarm_warnings)

# coordinator/process/: the coordinator daemon and its command line (layer 3).
add_executable(swarm-coordinator process/coordinator_main.cpp)
target_link_libraries(swarm-coordinator PRIVATE swarm_shell swarm_wire swarm_record
  nlohmann_json::nlohmann_json swarm_warnings)
