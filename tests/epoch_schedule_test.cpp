#include "leader/structure/epoch_schedule.h"

#include <gtest/gtest.h>

namespace swarm {
namespace {

TEST(EpochScheduleTest, SwitchLandsOnItsTick) {
  EpochSchedule s;
  EXPECT_EQ(s.EpochAt(0), 0u);
  EXPECT_FALSE(s.Request(1, 10, 1).has_value());
  EXPECT_EQ(s.EpochAt(9), 0u);
  EXPECT_EQ(s.EpochAt(10), 1u);
  EXPECT_EQ(s.EpochAt(11), 1u);
}

TEST(EpochScheduleTest, NextTickWhenNoTickIsGiven) {
  EpochSchedule s;
  EXPECT_FALSE(s.Request(1, -1, 42).has_value());
  EXPECT_EQ(s.EpochAt(41), 0u);
  EXPECT_EQ(s.EpochAt(42), 1u);
}

// Two reshapes before the leader's next tick (the CLI right after `swarm up --detach`):
// the second lands on the tick after the first's instead of being refused.
TEST(EpochScheduleTest, AsSoonAsPossibleComesAfterAPendingSwitch) {
  EpochSchedule s;
  EXPECT_FALSE(s.Request(1, -1, 0).has_value());
  EXPECT_FALSE(s.Request(2, -1, 0).has_value());
  EXPECT_EQ(s.EpochAt(0), 1u);
  EXPECT_EQ(s.EpochAt(1), 2u);
}

TEST(EpochScheduleTest, RefusesGapsPastTicksAndOutOfOrderSwitches) {
  EpochSchedule s;
  EXPECT_EQ(s.Request(2, 10, 0).value(), "epoch 2 requested, expected 1");
  EXPECT_EQ(s.Request(1, 5, 6).value(), "tick 5 has passed (next tick is 6)");
  EXPECT_FALSE(s.Request(1, 20, 6).has_value());
  EXPECT_EQ(s.Request(2, 20, 6).value(), "tick 20 is not after the pending switch at tick 20");
  EXPECT_FALSE(s.Request(2, 30, 6).has_value());
  EXPECT_EQ(s.EpochAt(25), 1u);
  EXPECT_EQ(s.EpochAt(30), 2u);
}

TEST(EpochScheduleTest, HoldsAtScheduledTicksUntilTheEpochIsNamed) {
  EpochSchedule s({100, 200});
  EXPECT_FALSE(s.MustHold(99));
  EXPECT_TRUE(s.MustHold(100));
  EXPECT_FALSE(s.Request(1, 100, 100).has_value());
  EXPECT_FALSE(s.MustHold(100));
  EXPECT_TRUE(s.MustHold(200));
}

}  // namespace
}  // namespace swarm
