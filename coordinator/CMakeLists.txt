# coordinator/plan/: formation shapes, slot assignment, the surveillance planner and the swarm
# monitor.
# Layer 0: Eigen only.
add_library(swarm_coordinator_plan STATIC plan/formation.cpp plan/slot_assignment.cpp
  plan/swarm_monitor.cpp plan/surveillance_planner.cpp plan/membership.cpp)
target_include_directories(swarm_coordinator_plan PUBLIC ${SWARM_INCLUDE_ROOT})
target_link_libraries(swarm_coordinator_plan PUBLIC swarm_agent_control Eigen3::Eigen PRIVATE swarm_warnings)

# coordinator/journal/: the coordinator's journal (JSON Lines, validated on read), from which
# a restarted coordinator takes over a running realtime run. No DDS, so tested without a
# domain (layer 1, over the plan, as leader/checkpoint is over the structure).
add_library(swarm_coordinator_journal STATIC journal/coordinator_journal.cpp)
target_include_directories(swarm_coordinator_journal PUBLIC ${SWARM_INCLUDE_ROOT})
target_link_libraries(swarm_coordinator_journal PUBLIC swarm_coordinator_plan
  PRIVATE nlohmann_json::nlohmann_json swarm_warnings)

# coordinator/view/: the live view's model, its JSON and the page; the replay of a run
# folder. No DDS and no HTTP: tested alone (layer 2, beside sim/record).
add_library(swarm_view STATIC
  view/view_model.cpp
  view/view_json.cpp
  view/run_replay.cpp
  view/view_page.cpp)
target_include_directories(swarm_view PUBLIC ${SWARM_INCLUDE_ROOT})
target_link_libraries(swarm_view
  PUBLIC swarm_coordinator_plan swarm_leader_structure swarm_agent_control Eigen3::Eigen
  PRIVATE nlohmann_json::nlohmann_json swarm_warnings)

# coordinator/process/ (layer 3): the coordinator process. Its parts that need no DDS are a
# library of their own, tested without DDS: the command line's arguments resolved and
# checked for the run (cli_requests), the status JSON and table (status_table), and
# plan-surveillance (plan_surveillance). They use JSON, text formatting, the scenario
# loader and (plan-surveillance's band flown) the in-process runner, so they are not
# layer-0 math and stay here rather than in coordinator/plan/.
add_library(swarm_coordinator_cli STATIC
  process/cli_requests.cpp
  process/status_table.cpp
  process/plan_surveillance.cpp)
target_link_libraries(swarm_coordinator_cli
  PUBLIC swarm_coordinator_plan swarm_scenario_loader nlohmann_json::nlohmann_json
  PRIVATE swarm_runner swarm_warnings)

# The view's HTTP server (cpp-httplib): no DDS either, so its test runs without a domain.
add_library(swarm_view_server STATIC process/view_server.cpp)
target_link_libraries(swarm_view_server PUBLIC swarm_view PRIVATE PkgConfig::HTTPLIB Threads::Threads
  swarm_warnings)

# The process: CLI wiring (coordinator_main), the daemon (coordinator_daemon), its
# recording of the run (dds_recorder) and the CLI's client of the daemon (cli_client).
add_executable(swarm-coordinator
  process/coordinator_main.cpp
  process/coordinator_daemon.cpp
  process/dds_recorder.cpp
  process/cli_client.cpp)
# The runs folder `scripts/swarm` uses without SWARM_RUNS_DIR (scripts/swarmtools/paths.py),
# where the CLI finds the live run's record.
target_compile_definitions(swarm-coordinator PRIVATE SWARM_REPO_RUNS_DIR="${PROJECT_SOURCE_DIR}/runs")
target_link_libraries(swarm-coordinator PRIVATE swarm_coordinator_cli swarm_coordinator_journal
  swarm_shell swarm_signals
  swarm_qos swarm_requests swarm_wire swarm_record swarm_view_server nlohmann_json::nlohmann_json
  swarm_warnings)

# The slot assignment's cost per reshape (N = 100, 500, 1000; README "Measured here").
if(SWARM_BUILD_BENCHMARKS)
  find_package(benchmark REQUIRED)
  add_executable(swarm-bench-assign process/assignment_bench.cpp)
  target_link_libraries(swarm-bench-assign PRIVATE swarm_coordinator_plan benchmark::benchmark
    swarm_warnings)
endif()
