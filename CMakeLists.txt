cmake_minimum_required(VERSION 3.22)
project(swarmform VERSION 0.1.0 LANGUAGES C CXX)

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE RelWithDebInfo CACHE STRING "Build type" FORCE)
endif()

option(SWARM_WERROR "Treat compiler warnings as errors" OFF)
set(SWARM_SANITIZER "" CACHE STRING "Sanitizers to build with: '' or 'address,undefined'")
option(SWARM_BUILD_TESTS "Build the test suite" ON)
option(SWARM_BUILD_BENCHMARKS "Build the benchmarks" ON)

# Warnings apply to our own targets only (generated idlc code is compiled without
# them), through this interface target.
add_library(swarm_warnings INTERFACE)
target_compile_options(swarm_warnings INTERFACE
  -Wall -Wextra -Wpedantic -Wconversion -Wsign-conversion -Wshadow
  -Wnon-virtual-dtor -Wold-style-cast -Wcast-align -Wnull-dereference
  $<$<BOOL:${SWARM_WERROR}>:-Werror>)

if(SWARM_SANITIZER)
  if(NOT SWARM_SANITIZER STREQUAL "address,undefined" AND
     NOT SWARM_SANITIZER STREQUAL "address" AND
     NOT SWARM_SANITIZER STREQUAL "undefined")
    message(FATAL_ERROR "SWARM_SANITIZER='${SWARM_SANITIZER}': must be one of "
                        "'address', 'undefined', 'address,undefined'")
  endif()
  add_compile_options(-fsanitize=${SWARM_SANITIZER} -fno-omit-frame-pointer
                      -fno-sanitize-recover=undefined)
  add_link_options(-fsanitize=${SWARM_SANITIZER})
endif()

find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(yaml-cpp REQUIRED)
find_package(nlohmann_json REQUIRED)
find_package(CLI11 REQUIRED)
find_package(spdlog REQUIRED)
find_package(CycloneDDS REQUIRED)
find_package(Threads REQUIRED)
# cpp-httplib: Debian builds it as a library; its .pc carries the feature defines the
# library was built with (the header's classes must match it).
find_package(PkgConfig REQUIRED)
pkg_check_modules(HTTPLIB REQUIRED IMPORTED_TARGET cpp-httplib)

# Sources include each other from the repository root ("agent/control/unicycle.h").
set(SWARM_INCLUDE_ROOT ${PROJECT_SOURCE_DIR})

# Layer 0 (math, Eigen only), layer 1 (scenario model and loader; middleware), layer 2
# (process support, in-process runner, record), layer 3 (processes): docs/design.md.
add_subdirectory(agent)
add_subdirectory(leader)
add_subdirectory(coordinator)
add_subdirectory(config)
add_subdirectory(idl)
add_subdirectory(sim)

if(SWARM_BUILD_TESTS)
  enable_testing()
  find_package(GTest REQUIRED)
  add_subdirectory(tests)
endif()
