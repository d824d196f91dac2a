# The agent's control law: models, formation errors, controllers. Links only Eigen.
add_library(swarm_agent_lib STATIC
  unicycle.cpp
  virtual_leaders.cpp
  formation_errors.cpp
  formation_controller.cpp
  agent_core.cpp
  polar_controller.cpp
  sensor_footprint.cpp
  unicycle3d.cpp
  formation_controller3d.cpp
  input_disturbance.cpp
  robust_redesign.cpp)
target_include_directories(swarm_agent_lib PUBLIC ${SWARM_INCLUDE_ROOT})
target_link_libraries(swarm_agent_lib PUBLIC Eigen3::Eigen PRIVATE swarm_warnings)

# The process shell: one robot on DDS.
add_executable(swarm-agent agent_main.cpp)
target_link_libraries(swarm-agent PRIVATE swarm_shell swarm_warnings)
