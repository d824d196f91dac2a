#pragma once
// The DDS domain ids the tests use, in one place. A domain is usable on this host only if
// its fixed ports (7400 + 250 d and up) lie below the kernel's ephemeral port range
// (idl/discovery.h, dds::CheckDomain): 0..101 and 215..232 on a default Linux range.
//   0            the default of a user's run (SWARM_DOMAIN unset): no test uses it
//   10..99       the multi-process tests (tests/multiprocess/test_swarm.py, domain_for, whose
//                comment lists the offsets in use, ViewTest's 20 among them) and
//                the launcher's automatic domains (scripts/swarm), one run per domain
//   100..101,    the in-process DDS tests (tests/dds_test.cpp), chosen by pid so two
//   215..232     ctest jobs rarely share one; their topic names carry the pid, so sharing
//                is harmless
//   215..232     also the topology and start-up tests (tests/topology_test.cpp, four
//                consecutive ids of the range), which run alone (RUN_SERIAL)

#include <unistd.h>

#include <cstdint>

namespace swarm::test_support {

inline constexpr std::uint32_t kHighFirst = 215;
inline constexpr std::uint32_t kHighLast = 232;

/// The in-process DDS tests' domain for this process: 100, 101 or one of 215..232.
inline std::uint32_t InProcessDdsDomain() {
  constexpr std::uint32_t kCount = 2 + (kHighLast - kHighFirst + 1);
  const std::uint32_t k = static_cast<std::uint32_t>(::getpid()) % kCount;
  return k < 2 ? 100 + k : kHighFirst + (k - 2);
}

/// The topology test's domain for this process: one of 215..232; `offset` > 0: the next
/// ones in the range (wrapping), for the other tests of the same binary.
inline std::uint32_t TopologyDomain(std::uint32_t offset = 0) {
  return kHighFirst +
         (static_cast<std::uint32_t>(::getpid()) + offset) % (kHighLast - kHighFirst + 1);
}

}  // namespace swarm::test_support
