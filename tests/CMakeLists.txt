include(GoogleTest)

# One GoogleTest executable per source file under test. Math tests never start DDS.
function(swarm_add_unit_test name)
  add_executable(${name} ${name}.cpp)
  target_link_libraries(${name} PRIVATE ${ARGN} GTest::gtest_main swarm_warnings)
  target_compile_definitions(${name} PRIVATE SWARM_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
  gtest_discover_tests(${name} PROPERTIES LABELS unit TIMEOUT 120 DISCOVERY_TIMEOUT 60)
endfunction()

swarm_add_unit_test(unicycle_test swarm_agent_lib)
swarm_add_unit_test(formation_errors_test swarm_agent_lib)
swarm_add_unit_test(formation_controller_test swarm_agent_lib swarm_leader_lib)
swarm_add_unit_test(virtual_structure_test swarm_leader_lib)
swarm_add_unit_test(formation_test swarm_coordinator_lib)
swarm_add_unit_test(scenario_loader_test swarm_scenario_loader)
swarm_add_unit_test(simulation_test swarm_scenario_loader swarm_recorder)
swarm_add_unit_test(sim_cli_test swarm_sim_lib)
add_dependencies(sim_cli_test swarm-sim)
target_compile_definitions(sim_cli_test PRIVATE SWARM_SIM_EXE="$<TARGET_FILE:swarm-sim>")

if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/dds_tests.cmake AND TARGET swarm_dds)
  include(${CMAKE_CURRENT_SOURCE_DIR}/dds_tests.cmake)
endif()
