# Tests of the DDS layer (idl/dds.h and the swarm's topics, QoS, requests and signal
# watcher over it). Included from tests/CMakeLists.txt, where GTest is found and
# enable_testing() is called.
#
# Each test runs in its own process (gtest_discover_tests) on domain 100 + pid % 100 and on
# topic names suffixed with the pid, so concurrent ctest -j runs do not see each other's
# samples even if two pids share a domain. Domains 100..199 are therefore taken by this
# suite when it runs.
include(GoogleTest)

add_executable(dds_test ${CMAKE_CURRENT_LIST_DIR}/dds_test.cpp)
target_link_libraries(dds_test PRIVATE swarm_requests swarm_signals GTest::gtest_main
  swarm_warnings)
# The loopback config the tests use when CYCLONEDDS_URI is unset (a bare run).
target_compile_definitions(dds_test PRIVATE
  SWARM_CYCLONEDDS_XML="${PROJECT_SOURCE_DIR}/config/cyclonedds.xml")

# ChildProcess.* is the child half of a cross-process test, run only by that test.
gtest_discover_tests(dds_test
  TEST_FILTER "-ChildProcess.*"
  DISCOVERY_TIMEOUT 30
  PROPERTIES
    LABELS dds
    TIMEOUT 60
    ENVIRONMENT "CYCLONEDDS_URI=file://${PROJECT_SOURCE_DIR}/config/cyclonedds.xml")
