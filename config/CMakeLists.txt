# config/: the scenario files (*.yaml) and config/scenario/, the run's description as plain
# structs and the YAML loader that validates it (layer 1).

# The model: what a run is and the rules between its values (no YAML), so the in-process
# runner and math tests need no parser.
add_library(swarm_scenario STATIC
  scenario/scenario.cpp
  scenario/surveillance.cpp
  scenario/scenario_rules.cpp
  scenario/scalar_text.cpp
  scenario/did_you_mean.cpp
  scenario/config_error.cpp)
target_include_directories(swarm_scenario PUBLIC ${SWARM_INCLUDE_ROOT})
target_link_libraries(swarm_scenario
  PUBLIC swarm_agent_control swarm_leader_structure swarm_coordinator_plan Eigen3::Eigen
  PRIVATE swarm_warnings)

# The loader (section readers) and its YAML toolkit: the only yaml-cpp user.
add_library(swarm_scenario_loader STATIC scenario/scenario_loader.cpp scenario/yaml_reader.cpp)
target_link_libraries(swarm_scenario_loader PUBLIC swarm_scenario PRIVATE yaml-cpp swarm_warnings)
