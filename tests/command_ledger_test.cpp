#include "idl/command_ledger.h"

#include <gtest/gtest.h>

namespace swarm {
namespace {

TEST(CommandLedgerTest, ResendGetsTheFirstAnswer) {
  CommandLedger ledger;
  EXPECT_EQ(ledger.Check(7, 1), CommandLedger::Seen::kNew);
  EXPECT_EQ(ledger.Check(7, 1), CommandLedger::Seen::kPending);
  EXPECT_EQ(ledger.Find(7, 1), nullptr);
  ledger.Answer(7, 1, {false, "unknown formation", ""});
  EXPECT_EQ(ledger.Check(7, 1), CommandLedger::Seen::kAnswered);
  ASSERT_NE(ledger.Find(7, 1), nullptr);
  EXPECT_EQ(ledger.Find(7, 1)->reason, "unknown formation");
  // Same request id from another client is another request.
  EXPECT_EQ(ledger.Check(8, 1), CommandLedger::Seen::kNew);
}

TEST(CommandLedgerTest, ForgetsTheOldestBeyondCapacity) {
  CommandLedger ledger(2);
  ledger.Check(1, 1);
  ledger.Check(1, 2);
  ledger.Check(1, 3);
  EXPECT_EQ(ledger.Check(1, 1), CommandLedger::Seen::kNew);
  EXPECT_EQ(ledger.Check(1, 3), CommandLedger::Seen::kPending);
}

}  // namespace
}  // namespace swarm
