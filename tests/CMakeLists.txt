include(GoogleTest)

# What the C++ tests share (temp folders, the repository's scenarios, child processes; the
# test domain ranges in support/test_domains.h). No DDS, no YAML.
add_library(swarm_test_support STATIC support/test_support.cpp)
target_include_directories(swarm_test_support PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(swarm_test_support PUBLIC GTest::gtest PRIVATE swarm_warnings)
target_compile_definitions(swarm_test_support PRIVATE SWARM_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
# The repository's scenarios for the tests that load them (links the YAML loader).
add_library(swarm_test_scenarios STATIC support/scenarios.cpp)
target_link_libraries(swarm_test_scenarios
  PUBLIC swarm_scenario swarm_test_support PRIVATE swarm_scenario_loader swarm_warnings)

# One GoogleTest executable per source file under test. Math tests never start DDS.
function(swarm_add_unit_test name)
  add_executable(${name} ${name}.cpp)
  target_link_libraries(${name} PRIVATE ${ARGN} swarm_test_support GTest::gtest_main swarm_warnings)
  target_compile_definitions(${name} PRIVATE SWARM_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
  gtest_discover_tests(${name} PROPERTIES LABELS unit TIMEOUT 120 DISCOVERY_TIMEOUT 60)
endfunction()

swarm_add_unit_test(unicycle_test swarm_agent_control)
swarm_add_unit_test(formation_errors_test swarm_agent_control)
swarm_add_unit_test(formation_controller_test swarm_agent_control swarm_leader_structure)
swarm_add_unit_test(hold_law_test swarm_test_scenarios swarm_scenario_loader swarm_record swarm_runner
  swarm_leader_structure)
swarm_add_unit_test(virtual_structure_test swarm_leader_structure)
swarm_add_unit_test(leader_prediction_test swarm_agent_control swarm_leader_structure)
swarm_add_unit_test(formation_test swarm_coordinator_plan)
swarm_add_unit_test(slot_assignment_test swarm_coordinator_plan)
swarm_add_unit_test(scenario_loader_test swarm_scenario_loader)
swarm_add_unit_test(simulation_test swarm_test_scenarios swarm_scenario_loader swarm_record swarm_runner)
swarm_add_unit_test(agent_batch_test swarm_test_scenarios swarm_scenario_loader swarm_record swarm_runner
  swarm_coordinator_plan swarm_leader_structure)
swarm_add_unit_test(sim_cli_test swarm_runner nlohmann_json::nlohmann_json)
swarm_add_unit_test(agent_core_test swarm_agent_control)
swarm_add_unit_test(polar_controller_test swarm_agent_control)
swarm_add_unit_test(robust_redesign_test swarm_agent_control)
swarm_add_unit_test(robust_redesign3d_test swarm_agent_control)
swarm_add_unit_test(robust_run_test swarm_test_scenarios swarm_scenario_loader swarm_runner)
swarm_add_unit_test(surveillance_sim_test swarm_test_scenarios swarm_scenario_loader swarm_record swarm_runner)
swarm_add_unit_test(surveillance_flight_test swarm_test_scenarios swarm_scenario_loader swarm_record
  swarm_runner)
swarm_add_unit_test(formation_controller3d_test swarm_agent_control)
swarm_add_unit_test(epoch_schedule_test swarm_leader_structure)
swarm_add_unit_test(leader_checkpoint_test swarm_leader_checkpoint nlohmann_json::nlohmann_json)
swarm_add_unit_test(swarm_monitor_test swarm_coordinator_plan)
swarm_add_unit_test(membership_test swarm_coordinator_plan)
swarm_add_unit_test(coordinator_journal_test swarm_coordinator_journal)
swarm_add_unit_test(surveillance_planner_test swarm_coordinator_plan)
swarm_add_unit_test(sensor_footprint_test swarm_agent_control)
swarm_add_unit_test(command_ledger_test swarm_dds)
swarm_add_unit_test(wire_test swarm_wire)
swarm_add_unit_test(discovery_test swarm_discovery)
swarm_add_unit_test(scenario_rules_test swarm_scenario)
swarm_add_unit_test(shell_test swarm_shell)
swarm_add_unit_test(cli_requests_test swarm_coordinator_cli)
swarm_add_unit_test(status_table_test swarm_coordinator_cli)
swarm_add_unit_test(plan_surveillance_test swarm_coordinator_cli)
swarm_add_unit_test(mcap_writer_test swarm_record)
swarm_add_unit_test(run_mcap_test swarm_test_scenarios swarm_scenario_loader swarm_record
  nlohmann_json::nlohmann_json)
swarm_add_unit_test(realtime_recorder_test swarm_test_scenarios swarm_scenario_loader swarm_record
  nlohmann_json::nlohmann_json)
swarm_add_unit_test(recording_resume_test swarm_test_scenarios swarm_scenario_loader swarm_record
  nlohmann_json::nlohmann_json)
swarm_add_unit_test(runner_equivalence_test swarm_test_scenarios swarm_scenario_loader swarm_record swarm_runner
  swarm_agent_setup swarm_wire)
swarm_add_unit_test(view_model_test swarm_view nlohmann_json::nlohmann_json)
swarm_add_unit_test(view_server_test swarm_view_server PkgConfig::HTTPLIB nlohmann_json::nlohmann_json)
add_dependencies(sim_cli_test swarm-sim)
target_compile_definitions(sim_cli_test PRIVATE SWARM_SIM_EXE="$<TARGET_FILE:swarm-sim>")

# Checks of the repository itself (Python, stdlib only, no build products): the layers of
# docs/design.md kept by the includes; every document, section and source file that the
# code and the docs cite exists.
foreach(py_check layers_test docs_citations_test)
  add_test(NAME repo.${py_check} COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/${py_check}.py)
  set_tests_properties(repo.${py_check} PROPERTIES LABELS unit TIMEOUT 60)
endforeach()
# run.mcap of a swarm-sim run read back with @mcap/core (node; scripts/setup installs the
# reader into tests/mcap/node_modules, and the test fails, not skips, without it).
add_test(NAME repo.run_mcap COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/mcap/run_mcap_test.py)
set_tests_properties(repo.run_mcap PROPERTIES LABELS unit TIMEOUT 120
  ENVIRONMENT "SWARM_SIM_EXE=$<TARGET_FILE:swarm-sim>")
# The Python package the launcher, the benchmark and the multi-process tests share.
add_test(NAME repo.swarmtools
         COMMAND /usr/bin/python3 ${PROJECT_SOURCE_DIR}/scripts/swarmtools/test_swarmtools.py)
set_tests_properties(repo.swarmtools PROPERTIES LABELS unit TIMEOUT 120)

if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/dds_tests.cmake AND TARGET swarm_dds)
  include(${CMAKE_CURRENT_SOURCE_DIR}/dds_tests.cmake)
endif()

# Multi-process tests: own domain ids, bounded in time, every process stopped by PID.
add_executable(topology_test topology_test.cpp)
target_link_libraries(topology_test PRIVATE CycloneDDS::ddsc swarm_qos swarm_wire swarm_shell swarm_leader_structure swarm_test_support GTest::gtest_main swarm_warnings)
target_compile_definitions(topology_test PRIVATE
  SWARM_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
  SWARM_AGENT_EXE="$<TARGET_FILE:swarm-agent>"
  SWARM_COORDINATOR_EXE="$<TARGET_FILE:swarm-coordinator>")
add_dependencies(topology_test swarm-agent swarm-coordinator)
add_test(NAME multiprocess.topology COMMAND topology_test)
set_tests_properties(multiprocess.topology PROPERTIES LABELS multiprocess TIMEOUT 90 RUN_SERIAL TRUE)

# Every command of README.md's code blocks, as written (tests/readme_test.py): the
# normal build's paths, so scripts/test --sanitize leaves it out (label readme).
add_test(NAME readme.commands COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/readme_test.py)
set_tests_properties(readme.commands PROPERTIES LABELS "multiprocess;readme" RUN_SERIAL TRUE
  TIMEOUT 900)

# The distributed swarm end to end: one ctest entry per test class of a script in
# tests/multiprocess/, run serially so one run's processes do not starve another's.
function(swarm_add_multiprocess_tests script)
  foreach(mp_case ${ARGN})
    add_test(NAME multiprocess.${mp_case}
             COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/multiprocess/${script} ${mp_case})
    set_tests_properties(multiprocess.${mp_case} PROPERTIES
      LABELS multiprocess RUN_SERIAL TRUE TIMEOUT 900
      ENVIRONMENT "SWARM_BUILD_DIR=${CMAKE_BINARY_DIR};SWARM_BIN_DIR=${CMAKE_BINARY_DIR}")
  endforeach()
endfunction()
swarm_add_multiprocess_tests(test_swarm.py LockstepTest Lockstep3DTest AssignmentLockstepTest
  RealtimeTest DiscoveryTest CliErrorTest SurveillanceTest FeatureLockstepTest ViewTest
  CoordinatorKillTest LeaderRestartTest CoordinatorRestartTest)
# Agents lost, added and removed at runtime, faults injected and scored.
swarm_add_multiprocess_tests(test_membership.py AgentLossTest SpareUavTest FaultInjectionTest
  LockstepLossTest)
# Realtime runs as accurate as lockstep (issue #13).
swarm_add_multiprocess_tests(test_fidelity.py FidelityTest)
