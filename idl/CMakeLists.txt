# idl/: the DDS topics (swarm.idl -> C via idlc), the generic C++ RAII layer over the
# Cyclone DDS C API (dds.h) and, over it, the swarm's topics, QoS, requests and wire
# conversions (layer 1); the process support the shells share (layer 2: shell.h,
# signals.h).

# idlc_generate makes an INTERFACE library whose generated swarm.c would be compiled into
# every target that links it; swarm_idl compiles it once. The generated code is C (it uses
# _Alignof and compound literals) and is built without our warning flags.
idlc_generate(TARGET swarm_idl_gen FILES swarm.idl WARNINGS no-implicit-extensibility)

get_target_property(_swarm_idl_sources swarm_idl_gen INTERFACE_SOURCES)
get_target_property(_swarm_idl_includes swarm_idl_gen INTERFACE_INCLUDE_DIRECTORIES)
add_library(swarm_idl STATIC ${_swarm_idl_sources})
add_dependencies(swarm_idl swarm_idl_gen_generate)
# SYSTEM: the generated header is not ours to keep warning-free under -Wpedantic etc.
target_include_directories(swarm_idl SYSTEM PUBLIC ${_swarm_idl_includes})
target_link_libraries(swarm_idl PUBLIC CycloneDDS::ddsc)

# Who discovers whom: the Cyclone configuration per (domain, discovery mode, role). Pure C++,
# so its tests need no DDS.
add_library(swarm_discovery STATIC discovery.cpp)
target_include_directories(swarm_discovery PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(swarm_discovery PRIVATE swarm_warnings)

# The generic RAII wrapper over the Cyclone C API: no swarmform type, no generated header.
add_library(swarm_dds STATIC dds.cpp)
target_include_directories(swarm_dds PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(swarm_dds PUBLIC CycloneDDS::ddsc PRIVATE swarm_warnings)

# swarm.idl's types as topics (traits, run clock) and the QoS every topic uses.
add_library(swarm_topics STATIC topics.cpp)
target_link_libraries(swarm_topics PUBLIC swarm_dds swarm_idl PRIVATE swarm_warnings)
add_library(swarm_qos STATIC qos.cpp)
target_link_libraries(swarm_qos PUBLIC swarm_topics PRIVATE swarm_warnings)

# The request/acknowledge pattern of every command (requests.h, command_ledger.h).
add_library(swarm_requests STATIC requests.cpp)
target_link_libraries(swarm_requests PUBLIC swarm_qos PRIVATE swarm_warnings)

# Conversions and validation between IDL samples and the layer-0 types.
add_library(swarm_wire STATIC wire.cpp)
target_link_libraries(swarm_wire
  PUBLIC swarm_idl swarm_agent_control swarm_leader_structure swarm_coordinator_plan
  PRIVATE swarm_dds swarm_warnings)

# Process support (layer 2): SIGINT/SIGTERM as a stop request a DDS loop waits on ...
add_library(swarm_signals STATIC signals.cpp)
target_link_libraries(swarm_signals PUBLIC swarm_dds PRIVATE swarm_warnings)

# ... process logs (spdlog, time and level on every line, --log-level) ...
add_library(swarm_log STATIC log.cpp)
target_include_directories(swarm_log PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(swarm_log PUBLIC spdlog::spdlog CLI11::CLI11 PRIVATE swarm_warnings)

# ... and what the shells share: run options and their environment, opening the domain,
# loading the scenario, the run's timing, the catch-once main.
add_library(swarm_shell STATIC shell.cpp)
target_link_libraries(swarm_shell
  PUBLIC swarm_topics swarm_signals swarm_discovery swarm_scenario_loader swarm_log CLI11::CLI11
  PRIVATE swarm_warnings)
