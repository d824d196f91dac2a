// idl/shell.h: the run's timing derived once, and the environment behind the options'
// defaults. No DDS is started.
#include "idl/shell.h"

#include <gtest/gtest.h>
#include <stdlib.h>

#include <cmath>
#include <stdexcept>
#include <string>

namespace swarm::shell {
namespace {

Scenario ScenarioWith(double dt, double duration) {
  Scenario s;
  s.dt = dt;
  s.duration = duration;
  return s;
}

TEST(RunTimingTest, LockstepTicksAtTheScenarioDtAsSwarmSimDoes) {
  RunOptions o;
  o.clock = "lockstep";
  o.rate_hz = 20.0;  // ignored in lockstep
  const Scenario s = ScenarioWith(0.001, 80.0);
  const RunTiming t = TimingOf(o, s);
  EXPECT_TRUE(t.Lockstep());
  EXPECT_EQ(t.clock, dds::RunClock::kLockstep);
  EXPECT_EQ(t.dt, 0.001);
  EXPECT_EQ(t.last_tick, s.TickCount());
  EXPECT_EQ(t.last_tick, 80000);
  EXPECT_EQ(t.period_ns, 1000000);
  // A reshape at t lands on the tick swarm-sim applies it at.
  EXPECT_EQ(t.TickOf(20.0), s.TickOf(20.0));
  EXPECT_EQ(t.TickOf(20.0), 20000);
  EXPECT_EQ(t.TimeOf(20000), 20000 * 0.001);
}

TEST(RunTimingTest, RealtimeTicksAtTheRate) {
  RunOptions o;
  o.clock = "realtime";
  o.rate_hz = 20.0;
  const RunTiming t = TimingOf(o, ScenarioWith(0.001, 60.0));
  EXPECT_FALSE(t.Lockstep());
  EXPECT_EQ(t.clock, dds::RunClock::kRealtime);
  EXPECT_EQ(t.dt, 1.0 / 20.0);
  EXPECT_EQ(t.last_tick, 1200);
  EXPECT_EQ(t.period_ns, 50000000);
  EXPECT_EQ(t.TickOf(8.0), 160);
  // A rate whose period is no whole number of ns: rounded once, here.
  o.rate_hz = 30.0;
  const RunTiming third = TimingOf(o, ScenarioWith(0.01, 1.0));
  EXPECT_EQ(third.period_ns, 33333333);
  EXPECT_EQ(third.last_tick, 30);
}

TEST(DomainIdTest, ParsesValidValues) {
  EXPECT_EQ(ParseDomainId("0"), 0u);
  EXPECT_EQ(ParseDomainId("232"), 232u);
  EXPECT_EQ(ParseDomainId("17"), 17u);
}

TEST(DomainIdTest, RejectsBadValuesWithMessage) {
  for (const char* bad : {"", "233", "-1", "+3", " 3", "3 ", "abc", "1e2", "99999999999"}) {
    try {
      ParseDomainId(bad, "SWARM_DOMAIN");
      ADD_FAILURE() << "accepted '" << bad << "'";
    } catch (const std::invalid_argument& e) {
      EXPECT_EQ(std::string(e.what()),
                std::string("SWARM_DOMAIN = '") + bad + "': must be an integer in [0, 232]");
    }
  }
}

TEST(DomainIdTest, ReadsEnvironment) {
  ASSERT_EQ(::setenv("SWARM_DOMAIN", "42", 1), 0);
  EXPECT_EQ(DomainIdFromEnvironment(), 42u);
  EXPECT_EQ(ResolveDomain(std::nullopt), 42u);
  EXPECT_EQ(ResolveDomain(7u), 7u);
  ASSERT_EQ(::setenv("SWARM_DOMAIN", "x", 1), 0);
  EXPECT_THROW(DomainIdFromEnvironment(), std::invalid_argument);
  ASSERT_EQ(::unsetenv("SWARM_DOMAIN"), 0);
  EXPECT_EQ(DomainIdFromEnvironment(5), 5u);
}

TEST(DiscoveryModeTest, OptionThenEnvironmentThenStar) {
  ASSERT_EQ(::unsetenv("SWARM_DISCOVERY"), 0);
  EXPECT_EQ(ResolveDiscovery(std::nullopt), dds::DiscoveryMode::kStar);
  ASSERT_EQ(::setenv("SWARM_DISCOVERY", "mesh", 1), 0);
  EXPECT_EQ(ResolveDiscovery(std::nullopt), dds::DiscoveryMode::kMesh);
  EXPECT_EQ(ResolveDiscovery(std::string("star")), dds::DiscoveryMode::kStar);
  ASSERT_EQ(::unsetenv("SWARM_DISCOVERY"), 0);
}

}  // namespace
}  // namespace swarm::shell
