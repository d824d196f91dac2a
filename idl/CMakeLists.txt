# idl/: the DDS topics (swarm.idl -> C via idlc) and the C++ RAII layer over the Cyclone
# DDS C API (dds.h).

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

add_library(swarm_dds STATIC dds.cpp)
target_include_directories(swarm_dds PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(swarm_dds
  PUBLIC swarm_idl CycloneDDS::ddsc
  PRIVATE swarm_warnings)
# The loopback Cyclone config used when CYCLONEDDS_URI is unset (see
# swarm::dds::ConfigureFromEnvironment).
target_compile_definitions(swarm_dds PRIVATE
  SWARM_CYCLONEDDS_XML="${PROJECT_SOURCE_DIR}/config/cyclonedds.xml")

# Conversions and validation between IDL samples and the layer-0 types.
add_library(swarm_wire STATIC wire.cpp)
target_include_directories(swarm_wire PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(swarm_wire
  PUBLIC swarm_dds swarm_agent_control swarm_leader_structure
  PRIVATE swarm_warnings)

# What the process shells share (layer 2): run options, opening the domain, loading the
# scenario, the catch-once main.
add_library(swarm_shell STATIC shell.cpp)
target_include_directories(swarm_shell PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(swarm_shell
  PUBLIC swarm_dds swarm_discovery swarm_scenario_loader CLI11::CLI11
  PRIVATE swarm_warnings)
