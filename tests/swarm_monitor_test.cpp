#include "coordinator/plan/swarm_monitor.h"

#include <gtest/gtest.h>

namespace swarm {
namespace {

TEST(SwarmMonitorTest, AliveWithinTheLease) {
  SwarmMonitor m(3, 1000);
  EXPECT_EQ(m.AliveCount(0), 0);
  m.Observe(2, 100, 5, 0, 0.1, 1.0, 0.01, ControlMode::kFeedbackLinearization);
  EXPECT_TRUE(m.Alive(2, 1100));
  EXPECT_FALSE(m.Alive(2, 1101));
  EXPECT_FALSE(m.Alive(1, 0));
  EXPECT_EQ(m.AliveCount(500), 1);
  EXPECT_THROW(m.Observe(4, 0, 0, 0, 0, 0, 0, ControlMode::kPolar), std::out_of_range);
  EXPECT_THROW(m.Observe(0, 0, 0, 0, 0, 0, 0, ControlMode::kPolar), std::out_of_range);
}

TEST(SwarmMonitorTest, EpochAndTickProgress) {
  SwarmMonitor m(2, 1000);
  m.Observe(1, 0, 10, 1, 0, 0, 0, ControlMode::kFeedbackLinearization);
  EXPECT_FALSE(m.AllReached(1));
  m.Observe(2, 0, 9, 1, 0, 0, 0, ControlMode::kFeedbackLinearization);
  EXPECT_TRUE(m.AllReached(1));
  EXPECT_FALSE(m.AllAtTick(10));
  m.Observe(2, 0, 10, 1, 0, 0, 0, ControlMode::kFeedbackLinearization);
  EXPECT_TRUE(m.AllAtTick(10));
}

}  // namespace
}  // namespace swarm
