# The in-process world: scenario model, its YAML loader (the only yaml-cpp user), the
# lockstep runner and the run recorder.
add_library(swarm_sim_lib STATIC scenario.cpp simulation.cpp surveillance.cpp)
target_include_directories(swarm_sim_lib PUBLIC ${SWARM_INCLUDE_ROOT})
target_link_libraries(swarm_sim_lib
  PUBLIC swarm_agent_lib swarm_leader_lib swarm_coordinator_lib Eigen3::Eigen
  PRIVATE swarm_warnings)

add_library(swarm_scenario_loader STATIC scenario_loader.cpp)
target_link_libraries(swarm_scenario_loader PUBLIC swarm_sim_lib PRIVATE yaml-cpp swarm_warnings)

add_library(swarm_recorder STATIC run_recorder.cpp)
target_link_libraries(swarm_recorder PUBLIC swarm_sim_lib PRIVATE nlohmann_json::nlohmann_json swarm_warnings)
target_compile_definitions(swarm_recorder PRIVATE SWARM_SOURCE_DIR="${PROJECT_SOURCE_DIR}")

add_executable(swarm-sim sim_main.cpp)
target_link_libraries(swarm-sim PRIVATE swarm_scenario_loader swarm_recorder CLI11::CLI11
  nlohmann_json::nlohmann_json swarm_warnings)

if(SWARM_BUILD_BENCHMARKS)
  find_package(benchmark REQUIRED)
  add_executable(swarm-bench-sim sim_bench.cpp)
  target_link_libraries(swarm-bench-sim PRIVATE swarm_sim_lib benchmark::benchmark swarm_warnings)
endif()

# The ground target of surveillance runs as its own process (publishes TargetState).
add_executable(swarm-target target_main.cpp)
target_link_libraries(swarm-target PRIVATE swarm_shell swarm_warnings)

# The DDS floor of scripts/bench_swarm: one LeaderState publisher, N subscriber processes.
add_executable(swarm-dds-probe dds_probe.cpp)
target_link_libraries(swarm-dds-probe PRIVATE swarm_shell swarm_warnings)
