// The coordinator's journal (coordinator/journal/coordinator_journal.h), without DDS: what
// the writer writes reads back exactly (slots bit for bit), the rules a journal must keep
// are enforced with FILE:LINE, the field and the rule, a line the kill cut is dropped and
// cut off before appending, and the slots a restarted coordinator writes again are those
// the lost writer held.

#include "coordinator/journal/coordinator_journal.h"

#include <gtest/gtest.h>

#include <cmath>
#include <string>
#include <vector>

#include "tests/support/test_support.h"

namespace swarm {
namespace {

using test_support::ReadAll;
using test_support::TempDir;

const JournalRun kRun{"table1_hexagon", 3, "realtime", 0.05};

Formation Line3(const std::string& name, double scale) {
  // Doubles with long expansions: they must read back bit for bit.
  return {name,
          {{scale / 3.0, 0.1, 0.0},
           {scale * std::sqrt(2.0), -2.0 / 3.0, 0.0},
           {scale * M_PI, 3.0, 0.0}}};
}

JournalEpoch Epoch(std::uint32_t number, EpochSource source, std::vector<bool> members,
                   std::optional<ClientRequest> client = std::nullopt) {
  return {number, source, Line3("line", 1.0), Line3("line", 1.0 + number), std::move(members),
          client};
}

/// A journal written by the writer into `dir`; returns its path.
std::string WriteSample(const TempDir& dir) {
  const std::string path = dir.path() + "/coordinator.journal";
  JournalWriter w = JournalWriter::Create(path, kRun);
  w.Clock(123456789);
  w.InForce(0, 0.0);
  w.Epoch(Epoch(1, EpochSource::kCli, {true, true, true}, ClientRequest{77, 5}));
  w.LeaderAnswer(1, true, "");
  w.CliAnswer({{77, 5}, true, "", "epoch 1"});
  w.InForce(1, 4.25);
  w.Member(3, MemberState::kLost);
  w.Epoch(Epoch(2, EpochSource::kReplan, {true, true, false}));
  w.LeaderAnswer(2, false, "tick 3 has passed");
  w.Epoch(Epoch(2, EpochSource::kSchedule, {true, true, false}));
  w.Recording({1, 2, 3, 0.25});
  return path;
}

TEST(CoordinatorJournal, WhatIsWrittenReadsBackExactly) {
  TempDir dir;
  const CoordinatorJournal j = ReadJournal(WriteSample(dir));
  EXPECT_EQ(j.run.scenario, "table1_hexagon");
  EXPECT_EQ(j.run.agents, 3);
  EXPECT_EQ(j.run.clock, "realtime");
  EXPECT_EQ(j.run.dt, 0.05);
  ASSERT_EQ(j.epochs.size(), 2U);  // 1 accepted; 2 refused, then published again
  const JournalEpoch& one = j.epochs.at(1);
  EXPECT_EQ(one.source, EpochSource::kCli);
  ASSERT_TRUE(one.client);
  EXPECT_EQ(*one.client, (ClientRequest{77, 5}));
  const Formation expected = Line3("line", 2.0);
  for (std::size_t i = 0; i < 3; ++i) {
    EXPECT_EQ(one.formation.slots[i].d, expected.slots[i].d) << i;  // bit for bit
    EXPECT_EQ(one.formation.slots[i].alpha, expected.slots[i].alpha) << i;
    EXPECT_EQ(one.design.slots[i].d, Line3("line", 1.0).slots[i].d) << i;
  }
  EXPECT_EQ(j.epochs.at(2).source, EpochSource::kSchedule);
  EXPECT_EQ(j.epochs.at(2).members, (std::vector<bool>{true, true, false}));
  ASSERT_TRUE(j.pending);
  EXPECT_EQ(*j.pending, 2U);
  EXPECT_EQ(j.LastAccepted(), 1U);
  EXPECT_EQ(j.NextEpoch(), 3U);
  EXPECT_EQ(j.scheduled, 1U);  // the schedule's epoch 2
  EXPECT_EQ(j.in_force, (std::vector<std::pair<std::uint32_t, double>>{{0, 0.0}, {1, 4.25}}));
  EXPECT_EQ(j.members, (std::vector<MemberState>{MemberState::kMember, MemberState::kMember,
                                                 MemberState::kLost}));
  ASSERT_EQ(j.cli_answers.size(), 1U);
  EXPECT_EQ(j.cli_answers[0].payload, "epoch 1");
  ASSERT_TRUE(j.run_start_ns);
  EXPECT_EQ(*j.run_start_ns, 123456789);
  ASSERT_EQ(j.recording.size(), 1U);
  EXPECT_EQ(j.recording[0].missing_agent_steps, 3);
  EXPECT_EQ(j.recording[0].max_lag_s, 0.25);
  EXPECT_TRUE(j.gaps.empty());
  EXPECT_FALSE(j.dropped_partial_line);
}

TEST(CoordinatorJournal, AContinuedJournalKeepsItsRestartsAndGaps) {
  TempDir dir;
  const std::string path = WriteSample(dir);
  // A coordinator resumes, writes, is lost before its first row; a third one resumes.
  {
    JournalWriter w = JournalWriter::Continue(path, ReadJournal(path).whole_bytes);
    w.LeaderAnswer(2, true, "");
    w.Restart(6.5, "run-2.mcap");
    w.GapEnd(9.75);
    w.Recording({0, 0, 1, 0.1});
    w.Restart(12.0, "run-3.mcap");
  }
  {
    JournalWriter w = JournalWriter::Continue(path, ReadJournal(path).whole_bytes);
    w.Restart(12.0, "run-4.mcap");
  }
  const CoordinatorJournal j = ReadJournal(path);
  EXPECT_FALSE(j.pending);
  EXPECT_EQ(j.NextEpoch(), 3U);
  ASSERT_EQ(j.gaps.size(), 2U);  // the third restart continues the open gap of the second
  EXPECT_EQ(j.gaps[0].start, 6.5);
  EXPECT_EQ(j.gaps[0].end, 9.75);
  EXPECT_EQ(j.gaps[1].start, 12.0);
  EXPECT_FALSE(j.gaps[1].end);
  EXPECT_EQ(j.mcap_files, (std::vector<std::string>{"run-2.mcap", "run-3.mcap", "run-4.mcap"}));
  ASSERT_EQ(j.recording.size(), 4U);  // one per coordinator
  EXPECT_EQ(j.recording[1].missing_agent_steps, 1);
  EXPECT_EQ(j.recording[3].missing_agent_steps, 0);
}

TEST(CoordinatorJournal, ALineCutByTheKillIsDroppedAndCutOff) {
  TempDir dir;
  const std::string path = WriteSample(dir);
  const std::string whole = ReadAll(path);
  // A write(2) the kill cut at a page boundary: the line has no newline.
  dir.Write("coordinator.journal", whole + "{\"kind\":\"member\",\"agent\":2,\"sta");
  CoordinatorJournal j = ReadJournal(path);
  EXPECT_TRUE(j.dropped_partial_line);
  EXPECT_EQ(j.whole_bytes, whole.size());
  EXPECT_EQ(j.members[1], MemberState::kMember);
  {
    JournalWriter w = JournalWriter::Continue(path, j.whole_bytes);
    w.Member(2, MemberState::kLeaving);
  }
  EXPECT_EQ(ReadAll(path), whole + "{\"agent\":2,\"kind\":\"member\",\"state\":\"leaving\"}\n");
  j = ReadJournal(path);
  EXPECT_FALSE(j.dropped_partial_line);
  EXPECT_EQ(j.members[1], MemberState::kLeaving);
}

/// The message ParseJournal throws for `text`, or "" if it parses.
std::string ErrorOf(const std::string& text) {
  try {
    ParseJournal(text, "run/coordinator.journal");
  } catch (const JournalError& e) {
    return e.what();
  }
  return "";
}

const std::string kHeader =
    "{\"kind\":\"journal\",\"format\":\"swarm-coordinator journal\",\"version\":1,"
    "\"scenario\":\"s\",\"agents\":2,\"clock\":\"realtime\",\"dt\":0.05}\n";
const std::string kSlots = "{\"name\":\"line\",\"slots\":[[3,0,0],[3,3.14,0]]}";
std::string EpochLine(int epoch, const std::string& members = "11") {
  return "{\"kind\":\"epoch\",\"epoch\":" + std::to_string(epoch) +
         ",\"source\":\"cli\",\"design\":" + kSlots + ",\"formation\":" + kSlots +
         ",\"members\":\"" + members + "\"}\n";
}

TEST(CoordinatorJournal, BadContentIsRefusedWithFileLineFieldAndRule) {
  EXPECT_EQ(ErrorOf(kHeader + EpochLine(1)), "");
  EXPECT_EQ(ErrorOf(""), "run/coordinator.journal: empty (no journal line)");
  EXPECT_EQ(ErrorOf("{\"kind\":\"epoch\"}\n"),
            "run/coordinator.journal:1: kind = epoch: the first line must be the journal's "
            "(kind journal)");
  EXPECT_EQ(
      ErrorOf(kHeader + "not json\n").rfind("run/coordinator.journal:2: not a JSON object (", 0),
      0U);
  EXPECT_EQ(ErrorOf(kHeader + "[1,2]\n"), "run/coordinator.journal:2: must be a JSON object");
  EXPECT_EQ(ErrorOf(kHeader + "{\"kind\":\"gossip\"}\n")
                .rfind("run/coordinator.journal:2: kind = gossip: must be one of", 0),
            0U);
  EXPECT_EQ(ErrorOf(kHeader + EpochLine(2)),
            "run/coordinator.journal:2: epoch = 2: must be 1 (one after the last epoch the "
            "leader accepted)");
  EXPECT_EQ(ErrorOf(kHeader + EpochLine(1) + EpochLine(2)),
            "run/coordinator.journal:3: epoch = 2: epoch 1 still awaits the leader's answer "
            "(one reshape at a time)");
  EXPECT_EQ(ErrorOf(kHeader + EpochLine(1, "1")),
            "run/coordinator.journal:2: members = \"1\": must be one 0 or 1 per agent (2)");
  EXPECT_EQ(ErrorOf(kHeader + "{\"kind\":\"leader_answer\",\"epoch\":1,\"accepted\":true}\n"),
            "run/coordinator.journal:2: epoch = 1: no answer awaited for it (none is pending)");
  EXPECT_EQ(ErrorOf(kHeader + "{\"kind\":\"in_force\",\"epoch\":3,\"t\":1}\n"),
            "run/coordinator.journal:2: epoch = 3: no such epoch was published");
  EXPECT_EQ(ErrorOf(kHeader + "{\"kind\":\"in_force\",\"epoch\":0,\"t\":null}\n"),
            "run/coordinator.journal:2: t: must be a finite number, not null");
  EXPECT_EQ(ErrorOf(kHeader + "{\"kind\":\"member\",\"agent\":3,\"state\":\"lost\"}\n"),
            "run/coordinator.journal:2: agent = 3: must be in 1..2");
  EXPECT_EQ(ErrorOf(kHeader + "{\"kind\":\"member\",\"agent\":1,\"state\":\"gone\"}\n"),
            "run/coordinator.journal:2: state = gone: must be member, leaving or lost");
  EXPECT_EQ(ErrorOf(kHeader + "{\"kind\":\"gap_end\",\"t\":1}\n"),
            "run/coordinator.journal:2: kind = gap_end: no gap is open (it follows a restart "
            "line)");
  // A slot that is not a finite number, a formation with too few slots.
  std::string bad = EpochLine(1);
  bad.replace(bad.find("[3,3.14,0]"), 10, "[3,\"x\",0]");
  EXPECT_EQ(ErrorOf(kHeader + bad),
            "run/coordinator.journal:2: design.slots[1][1]: must be a finite number, not \"x\"");
  bad = EpochLine(1);
  bad.replace(bad.find(",[3,3.14,0]"), 11, "");
  EXPECT_EQ(ErrorOf(kHeader + bad),
            "run/coordinator.journal:2: design.slots: has 1 slots: must have one per agent (2)");
  // An epoch in force in the recording cannot have been refused.
  EXPECT_EQ(ErrorOf(kHeader + EpochLine(1) + "{\"kind\":\"in_force\",\"epoch\":1,\"t\":2}\n" +
                    "{\"kind\":\"leader_answer\",\"epoch\":1,\"accepted\":false}\n"),
            "run/coordinator.journal:4: accepted = false: epoch 1 is in force in the recording "
            "(the leader took it)");
  EXPECT_EQ(ErrorOf("{\"kind\":\"journal\",\"format\":\"swarm-coordinator journal\","
                    "\"version\":2,\"scenario\":\"s\",\"agents\":2,\"clock\":\"realtime\","
                    "\"dt\":0.05}\n"),
            "run/coordinator.journal:1: version = 2: this coordinator reads version 1");
}

TEST(CoordinatorJournal, AJournalOfAnotherRunIsNamed) {
  CoordinatorJournal j;
  j.run = kRun;
  EXPECT_FALSE(JournalRunMismatch(j, kRun));
  JournalRun other = kRun;
  other.agents = 4;
  EXPECT_EQ(JournalRunMismatch(j, other), "agents = 3: this run has 4");
  other = kRun;
  other.dt = 0.02;
  EXPECT_EQ(JournalRunMismatch(j, other), "dt = 0.05: this run's tick is 0.02 s (another --rate)");
  other = kRun;
  other.scenario = "polygon30";
  EXPECT_EQ(JournalRunMismatch(j, other), "scenario = table1_hexagon: this run's is polygon30");
}

TEST(CoordinatorJournal, MissingFileIsAJournalError) {
  TempDir dir;
  EXPECT_THROW(ReadJournal(dir.path() + "/coordinator.journal"), JournalError);
}

TEST(CoordinatorJournal, TheSlotsWrittenAgainAreThoseTheLostWriterHeld) {
  // Epoch 0: all; epoch 1 without agent 3 (lost); epoch 2 (pending) without agent 1.
  const std::map<std::uint32_t, std::vector<bool>> members = {
      {0, {true, true, true}}, {1, {true, true, false}}, {2, {false, true, false}}};
  EXPECT_EQ(LastSlotEpochs(members, 3), (std::vector<std::uint32_t>{1, 2, 0}));
}

}  // namespace
}  // namespace swarm
