# agent/control/: the agent's control law (models, formation errors, controllers, the agent
# core both runners step). Layer 0: Eigen only, no DDS, no YAML.
add_library(swarm_agent_control STATIC
  control/lane_math.cpp
  control/unicycle.cpp
  control/unicycle3d.cpp
  control/virtual_leaders.cpp
  control/leader_prediction.cpp
  control/formation_errors.cpp
  control/formation_controller.cpp
  control/hold_design.cpp
  control/formation_controller3d.cpp
  control/polar_controller.cpp
  control/robust_redesign.cpp
  control/robust_redesign3d.cpp
  control/input_disturbance.cpp
  control/sensor_footprint.cpp
  control/agent_core.cpp)
target_include_directories(swarm_agent_control PUBLIC ${SWARM_INCLUDE_ROOT})
# mvec: glibc's vector math, the lane functions of control/lane_math.h.
target_link_libraries(swarm_agent_control PUBLIC Eigen3::Eigen mvec m PRIVATE swarm_warnings)

# agent/setup/: the agent core a scenario describes, the one place where the run's model
# picks the plant and law (layer 1: on the scenario model, no YAML, no DDS).
add_library(swarm_agent_setup STATIC setup/agent_factory.cpp)
target_include_directories(swarm_agent_setup PUBLIC ${SWARM_INCLUDE_ROOT})
target_link_libraries(swarm_agent_setup PUBLIC swarm_agent_control swarm_scenario
  PRIVATE swarm_warnings)

# agent/process/: the process shell, one robot on DDS (layer 3).
add_executable(swarm-agent process/agent_main.cpp)
target_link_libraries(swarm-agent PRIVATE swarm_agent_setup swarm_shell swarm_signals swarm_qos swarm_wire
  swarm_warnings)
