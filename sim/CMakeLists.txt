# sim/record/: the rows a run reports and the files it writes (agents.csv, leaders.csv,
# summary.json, run.mcap), shared by swarm-sim and the coordinator's recorder (layer 2).
add_library(swarm_record STATIC record/run_samples.cpp record/surveillance_tally.cpp
  record/run_recorder.cpp record/realtime_recorder.cpp record/append_file.cpp record/mcap_writer.cpp
  record/run_mcap.cpp record/recording_resume.cpp record/foxglove_schemas.cpp)
target_include_directories(swarm_record PUBLIC ${SWARM_INCLUDE_ROOT})
target_link_libraries(swarm_record PUBLIC swarm_scenario PRIVATE nlohmann_json::nlohmann_json swarm_warnings)
target_compile_definitions(swarm_record PRIVATE SWARM_SOURCE_DIR="${PROJECT_SOURCE_DIR}")

# sim/runner/: the in-process lockstep runner and the surveillance flights the band advice
# flies (layer 2).
# runner/agent_batch.cpp: the vectorized fast path (AVX2 kernels selected at run time, the
# vector sin/cos/atan2 of glibc's libmvec).
add_library(swarm_runner STATIC runner/simulation.cpp runner/surveillance_flight.cpp
  runner/agent_batch.cpp)
target_include_directories(swarm_runner PUBLIC ${SWARM_INCLUDE_ROOT})
# No fused multiply-adds but the one written out: the kernel must do the per-agent law's
# arithmetic operation for operation (the per-agent code is compiled without FMA).
set_source_files_properties(runner/agent_batch.cpp PROPERTIES COMPILE_OPTIONS "-ffp-contract=off;-O3")
find_package(Threads REQUIRED)
target_link_libraries(swarm_runner PUBLIC swarm_scenario swarm_record Threads::Threads mvec m
  PRIVATE swarm_agent_setup swarm_warnings)

# sim/process/: the tools' processes (layer 3).
add_executable(swarm-sim process/sim_main.cpp)
target_link_libraries(swarm-sim PRIVATE swarm_runner swarm_scenario_loader swarm_record CLI11::CLI11
  nlohmann_json::nlohmann_json swarm_warnings)

if(SWARM_BUILD_BENCHMARKS)
  find_package(benchmark REQUIRED)
  add_executable(swarm-bench-sim process/sim_bench.cpp)
  target_link_libraries(swarm-bench-sim PRIVATE swarm_runner swarm_scenario_loader benchmark::benchmark
    swarm_warnings)
  # BM_TableOneAccuracy loads config/table1_hexagon.yaml from the source tree.
  target_compile_definitions(swarm-bench-sim PRIVATE SWARM_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
endif()

# The ground target of surveillance runs as its own process (publishes TargetState).
add_executable(swarm-target process/target_main.cpp)
target_link_libraries(swarm-target PRIVATE swarm_shell swarm_signals swarm_qos swarm_wire swarm_warnings)

# The DDS floor of scripts/bench_swarm: one LeaderState publisher, N subscriber processes.
add_executable(swarm-dds-probe process/dds_probe.cpp)
target_link_libraries(swarm-dds-probe PRIVATE swarm_shell swarm_signals swarm_qos swarm_warnings)
