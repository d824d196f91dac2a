// Tests of the DDS layer: the generic wrapper (idl/dds.h) with swarmform's topic types
// (idl/topics.h), their QoS (idl/qos.h), the request/acknowledge pattern (idl/requests.h)
// and the signal watcher (idl/signals.h).
//
// Isolation: each test uses a domain of the in-process DDS range chosen by pid
// (tests/support/test_domains.h) and topic names suffixed with the pid (see
// TestDomain/TopicName), so parallel ctest runs never exchange samples even when two pids
// share a domain. One test starts a child process (this binary, filtered to a
// publisher test that ctest does not list) to cross the loopback network; it is bounded
// in time and the child is killed by pid on every exit path.
#include "idl/dds.h"

#include <gtest/gtest.h>
#include <signal.h>
#include <spawn.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cstdlib>
#include <cstring>
#include <map>
#include <mutex>
#include <optional>
#include <stdexcept>
#include <string>
#include <thread>
#include <vector>

#include "idl/qos.h"
#include "idl/requests.h"
#include "idl/signals.h"
#include "idl/topics.h"
#include "tests/support/test_domains.h"

extern char** environ;

namespace swarm::dds {
namespace {

// The repository's loopback config (config/cyclonedds.xml, see tests/dds_tests.cmake).
const char* DefaultCycloneConfigPath() { return SWARM_CYCLONEDDS_XML; }

// ctest sets CYCLONEDDS_URI; a bare run of this binary may not, and without a config
// Cyclone would pick eth0 over lo.
void UseDefaultCycloneConfigIfUnset() {
  const char* const uri = std::getenv("CYCLONEDDS_URI");
  if (uri != nullptr && *uri != '\0') return;
  struct stat info {};
  if (::stat(DefaultCycloneConfigPath(), &info) != 0 || !S_ISREG(info.st_mode)) {
    throw std::runtime_error(std::string("no CYCLONEDDS_URI and no ") + DefaultCycloneConfigPath());
  }
  ::setenv("CYCLONEDDS_URI", (std::string("file://") + DefaultCycloneConfigPath()).c_str(), 1);
}

uint32_t TestDomain() {
  UseDefaultCycloneConfigIfUnset();
  if (const char* forced = std::getenv("SWARM_DDS_TEST_DOMAIN")) {
    return static_cast<uint32_t>(std::stoul(forced));
  }
  return swarm::test_support::InProcessDdsDomain();
}

std::string TopicName(const std::string& base) {
  if (const char* forced = std::getenv("SWARM_DDS_TEST_TOPIC_SUFFIX")) return base + forced;
  return base + "_" + std::to_string(::getpid());
}

constexpr dds_duration_t kTimeout = DDS_SECS(10);

// Waits for and takes exactly `count` valid samples (or fails the test).
template <class T>
std::vector<T> TakeN(Reader<T>& reader, const Participant& participant, std::size_t count) {
  WaitSet waitset(participant);
  waitset.Attach(reader);
  std::vector<T> all;
  std::vector<T> batch;
  const dds_time_t deadline = dds_time() + kTimeout;
  while (all.size() < count && dds_time() < deadline) {
    waitset.Wait(DDS_MSECS(100));
    reader.Take(batch, 1000);
    all.insert(all.end(), batch.begin(), batch.end());
  }
  EXPECT_EQ(all.size(), count);
  return all;
}

template <std::size_t N>
void Fill(double (&v)[N], double base) {
  for (std::size_t i = 0; i < N; ++i) v[i] = base + static_cast<double>(i);
}

template <std::size_t N>
void ExpectArrayEq(const double (&a)[N], const double (&b)[N]) {
  for (std::size_t i = 0; i < N; ++i) EXPECT_EQ(a[i], b[i]) << "index " << i;
}

// ---------------------------------------------------------------------------------------
// Errors and validation

TEST(DdsError, MessageNamesCallAndRetcode) {
  const DdsError error("dds_create_reader", DDS_RETCODE_BAD_PARAMETER);
  EXPECT_STREQ(error.what(), "dds_create_reader: Bad Parameter (DDS_RETCODE_BAD_PARAMETER)");
  EXPECT_EQ(error.Code(), DDS_RETCODE_BAD_PARAMETER);
  EXPECT_THROW(Check(DDS_RETCODE_TIMEOUT, "dds_write"), DdsError);
  EXPECT_EQ(Check(7, "dds_take"), 7);
}

TEST(DdsError, RealFailedCallIsReported) {
  const Participant participant(TestDomain());
  const Topic<swarm_LeaderState> topic(participant, TopicName("err"));
  // A negative max blocking time passes the builder but not dds_create_writer.
  try {
    const Writer<swarm_LeaderState> writer(topic, Qos().Reliable(-1));
    FAIL() << "expected DdsError";
  } catch (const DdsError& e) {
    EXPECT_EQ(std::string(e.what()).rfind("dds_create_writer: ", 0), 0u) << e.what();
    EXPECT_NE(std::string(e.what()).find("(DDS_RETCODE_"), std::string::npos) << e.what();
  }
  // A moved-from topic holds handle 0: the first call on it fails.
  Topic<swarm_LeaderState> from(participant, TopicName("err2"));
  const Topic<swarm_LeaderState> to(std::move(from));
  EXPECT_EQ(from.Handle(), 0);
  EXPECT_THROW(Reader<swarm_LeaderState>(from, StreamQos(Delivery::kReliable)), DdsError);
}

TEST(DdsError, RetcodeNameIgnoresSign) {
  EXPECT_EQ(RetcodeName(DDS_RETCODE_TIMEOUT), "DDS_RETCODE_TIMEOUT");
  EXPECT_EQ(RetcodeName(-DDS_RETCODE_TIMEOUT), "DDS_RETCODE_TIMEOUT");
  EXPECT_EQ(RetcodeName(-12345), "unknown return code");
}

TEST(DomainId, ParticipantRefusesAnIdBeyondThePortRange) {
  EXPECT_THROW(Participant(kMaxDomainId + 1), std::invalid_argument);
}

TEST(BoundedString, CopiesUpToTheBound) {
  swarm_FormationSlot slot{};
  const std::string longest(32, 'x');
  CopyBounded(slot.formation, longest, "FormationSlot.formation");
  EXPECT_EQ(BoundedView(slot.formation), longest);
  CopyBounded(slot.formation, "hexagon", "FormationSlot.formation");
  EXPECT_EQ(BoundedView(slot.formation), "hexagon");
}

TEST(BoundedString, RejectsOverflowInsteadOfTruncating) {
  swarm_FormationSlot slot{};
  CopyBounded(slot.formation, "line", "FormationSlot.formation");
  const std::string too_long(33, 'y');
  try {
    CopyBounded(slot.formation, too_long, "FormationSlot.formation");
    FAIL() << "accepted 33 characters";
  } catch (const std::length_error& e) {
    EXPECT_EQ(std::string(e.what()), "FormationSlot.formation = '" + too_long +
                                         "' (33 characters): must be at most 32 characters");
  }
  EXPECT_EQ(BoundedView(slot.formation), "line");  // untouched
  EXPECT_THROW(CopyBounded(slot.formation, std::string("a\0b", 3), "FormationSlot.formation"),
               std::invalid_argument);
}

TEST(Qos, RejectsBadValues) {
  EXPECT_THROW(Qos().KeepLast(0), std::invalid_argument);
  EXPECT_THROW(Qos().LivelinessAutomatic(0), std::invalid_argument);
  EXPECT_EQ(RunClockFromWire(0), RunClock::kLockstep);
  EXPECT_EQ(RunClockFromWire(1), RunClock::kRealtime);
  EXPECT_THROW(RunClockFromWire(2), std::invalid_argument);
}

TEST(Qos, ProfilesSetWhatTheyPromise) {
  const Qos slot = SlotQos();
  dds_reliability_kind_t reliability{};
  dds_duration_t blocking = 0;
  ASSERT_TRUE(dds_qget_reliability(slot.Get(), &reliability, &blocking));
  EXPECT_EQ(reliability, DDS_RELIABILITY_RELIABLE);
  dds_durability_kind_t durability{};
  ASSERT_TRUE(dds_qget_durability(slot.Get(), &durability));
  EXPECT_EQ(durability, DDS_DURABILITY_TRANSIENT_LOCAL);
  dds_history_kind_t history{};
  int32_t depth = 0;
  ASSERT_TRUE(dds_qget_history(slot.Get(), &history, &depth));
  EXPECT_EQ(history, DDS_HISTORY_KEEP_LAST);
  EXPECT_EQ(depth, 1);

  const Qos command = CommandQos();
  ASSERT_TRUE(dds_qget_history(command.Get(), &history, &depth));
  EXPECT_EQ(depth, kCommandDepth);
  ASSERT_TRUE(dds_qget_durability(command.Get(), &durability));
  EXPECT_EQ(durability, DDS_DURABILITY_VOLATILE);

  const Qos realtime = LeaderStateQos(RunClock::kRealtime);
  ASSERT_TRUE(dds_qget_reliability(realtime.Get(), &reliability, &blocking));
  EXPECT_EQ(reliability, DDS_RELIABILITY_BEST_EFFORT);
  const Qos lockstep = LeaderStateQos(RunClock::kLockstep);
  ASSERT_TRUE(dds_qget_reliability(lockstep.Get(), &reliability, &blocking));
  EXPECT_EQ(reliability, DDS_RELIABILITY_RELIABLE);
  EXPECT_EQ(blocking, kLockstepMaxBlocking);
  ASSERT_TRUE(dds_qget_history(lockstep.Get(), &history, &depth));
  EXPECT_EQ(history, DDS_HISTORY_KEEP_ALL);  // a lockstep run must not lose ticks
  const Qos lockstep_agents = AgentStateQos(RunClock::kLockstep);
  ASSERT_TRUE(dds_qget_history(lockstep_agents.Get(), &history, &depth));
  EXPECT_EQ(history, DDS_HISTORY_KEEP_ALL);
  dds_liveliness_kind_t agent_liveliness{};
  dds_duration_t agent_lease = 0;
  ASSERT_TRUE(dds_qget_liveliness(lockstep_agents.Get(), &agent_liveliness, &agent_lease));
  EXPECT_EQ(agent_liveliness, DDS_LIVELINESS_MANUAL_BY_TOPIC);

  for (const Qos* qos : {&slot, &command, &realtime, &lockstep}) {
    dds_liveliness_kind_t kind{};
    dds_duration_t lease = 0;
    ASSERT_TRUE(dds_qget_liveliness(qos->Get(), &kind, &lease));
    EXPECT_EQ(kind, DDS_LIVELINESS_AUTOMATIC);
    EXPECT_EQ(lease, kLivelinessLease);
    bool autodispose = true;
    ASSERT_TRUE(dds_qget_writer_data_lifecycle(qos->Get(), &autodispose));
    EXPECT_FALSE(autodispose);
  }
  const Qos copy = slot;  // deep copy
  ASSERT_TRUE(dds_qget_durability(copy.Get(), &durability));
  EXPECT_EQ(durability, DDS_DURABILITY_TRANSIENT_LOCAL);
}

// TopicTraits<T>::kHasHeapMembers decides whether Take may copy samples out of the loan.
// Guard it against IDL edits: walk the generated serializer ops of each flat type (and of
// the structs it nests, e.g. RequestHeader) and reject any member kind that is a pointer
// in C (unbounded string, sequence, external).
void ExpectFlatOps(const uint32_t* op, const char* type_name) {
  while (DDS_OP(*op) != DDS_OP_RTS) {
    ASSERT_EQ(DDS_OP(*op), DDS_OP_ADR) << type_name << ": unexpected op shape";
    ASSERT_EQ(*op & DDS_OP_FLAG_EXT, 0u) << type_name;
    const uint32_t type = DDS_OP_TYPE(*op);
    switch (type) {
      case DDS_OP_VAL_1BY:
      case DDS_OP_VAL_2BY:
      case DDS_OP_VAL_4BY:
      case DDS_OP_VAL_8BY:
      case DDS_OP_VAL_BLN:
        op += 2;
        break;
      case DDS_OP_VAL_BST:
        op += 3;
        break;
      case DDS_OP_VAL_ARR: {
        const uint32_t subtype = DDS_OP_SUBTYPE(*op);
        ASSERT_TRUE(subtype == DDS_OP_VAL_1BY || subtype == DDS_OP_VAL_2BY ||
                    subtype == DDS_OP_VAL_4BY || subtype == DDS_OP_VAL_8BY ||
                    subtype == DDS_OP_VAL_BLN)
            << type_name << ": array of non-primitive";
        op += 3;
        break;
      }
      case DDS_OP_VAL_EXT:  // a nested struct, inline in C: its ops are `jump` ops on
        ExpectFlatOps(op + static_cast<int16_t>(op[2] & 0xffffu), type_name);
        op += 3;
        break;
      default:
        FAIL() << type_name << " has a member of op type " << type
               << " (pointer in C?): update TopicTraits::kHasHeapMembers";
    }
  }
}

template <class T>
void ExpectFlat() {
  static_assert(!TopicTraits<T>::kHasHeapMembers);
  const dds_topic_descriptor_t& desc = TopicTraits<T>::Descriptor();
  EXPECT_EQ(desc.m_size, sizeof(T));
  ExpectFlatOps(desc.m_ops, desc.m_typename);
}

TEST(TopicTraits, FlatTypesHaveNoPointers) {
  ExpectFlat<swarm_LeaderState>();
  ExpectFlat<swarm_FormationSlot>();
  ExpectFlat<swarm_AgentState>();
  ExpectFlat<swarm_TargetState>();
  ExpectFlat<swarm_EpochSwitchRequest>();
  ExpectFlat<swarm_GuideRequest>();
  ExpectFlat<swarm_StatusRequest>();
  ExpectFlat<swarm_StopRequest>();
  EXPECT_TRUE(TopicTraits<swarm_ReshapeRequest>::kHasHeapMembers);
  EXPECT_TRUE(TopicTraits<swarm_CommandAck>::kHasHeapMembers);
}

// ---------------------------------------------------------------------------------------
// Round trips, one per topic type, within one participant

TEST(RoundTrip, LeaderState) {
  const Participant participant(TestDomain());
  const Topic<swarm_LeaderState> topic(participant, TopicName("leader"));
  const Qos qos = LeaderStateQos(RunClock::kLockstep);
  Writer<swarm_LeaderState> writer(topic, qos);
  Reader<swarm_LeaderState> reader(topic, qos);
  ASSERT_TRUE(writer.WaitForReaders(1, kTimeout));
  EXPECT_EQ(reader.SubscriptionMatchedCount(), 1u);

  swarm_LeaderState in{};
  in.tick = 12345678901ull;
  in.t = 1.25;
  in.epoch = 7;
  in.run_clock = swarm_RUN_CLOCK_LOCKSTEP;
  Fill(in.vl1_p, 1.0);
  Fill(in.vl1_v, 4.0);
  Fill(in.vl1_a, 7.0);
  Fill(in.vl2_p, 10.0);
  Fill(in.vl2_v, 13.0);
  Fill(in.vl2_a, 16.0);
  in.frame_angle = 0.5;
  in.frame_rate = -0.25;
  in.frame_accel = 0.125;
  in.path_heading = 3.0;
  in.speed = 2.5;
  in.stop = true;
  in.stamp_ns = -1234567890123;
  writer.Write(in);

  const std::vector<swarm_LeaderState> out = TakeN(reader, participant, 1);
  ASSERT_EQ(out.size(), 1u);
  const swarm_LeaderState& o = out[0];
  EXPECT_EQ(o.tick, in.tick);
  EXPECT_EQ(o.t, in.t);
  EXPECT_EQ(o.epoch, in.epoch);
  EXPECT_EQ(o.run_clock, in.run_clock);
  ExpectArrayEq(o.vl1_p, in.vl1_p);
  ExpectArrayEq(o.vl1_v, in.vl1_v);
  ExpectArrayEq(o.vl1_a, in.vl1_a);
  ExpectArrayEq(o.vl2_p, in.vl2_p);
  ExpectArrayEq(o.vl2_v, in.vl2_v);
  ExpectArrayEq(o.vl2_a, in.vl2_a);
  EXPECT_EQ(o.frame_angle, in.frame_angle);
  EXPECT_EQ(o.frame_rate, in.frame_rate);
  EXPECT_EQ(o.frame_accel, in.frame_accel);
  EXPECT_EQ(o.path_heading, in.path_heading);
  EXPECT_EQ(o.speed, in.speed);
  EXPECT_EQ(o.stop, in.stop);
  EXPECT_EQ(o.stamp_ns, in.stamp_ns);
}

TEST(RoundTrip, FormationSlot) {
  const Participant participant(TestDomain());
  const Topic<swarm_FormationSlot> topic(participant, TopicName("slot"));
  Writer<swarm_FormationSlot> writer(topic, SlotQos());
  Reader<swarm_FormationSlot> reader(topic, SlotQos());
  ASSERT_TRUE(writer.WaitForReaders(1, kTimeout));

  swarm_FormationSlot in{};
  in.agent_id = 4;
  in.epoch = 2;
  CopyBounded(in.formation, "hexagon", "FormationSlot.formation");
  in.d = 3.5;
  in.alpha = -1.0471975511965976;
  Fill(in.slot_b, 0.5);
  writer.Write(in);

  const std::vector<swarm_FormationSlot> out = TakeN(reader, participant, 1);
  ASSERT_EQ(out.size(), 1u);
  const swarm_FormationSlot& o = out[0];
  EXPECT_EQ(o.agent_id, in.agent_id);
  EXPECT_EQ(o.epoch, in.epoch);
  EXPECT_EQ(BoundedView(o.formation), "hexagon");
  EXPECT_EQ(o.d, in.d);
  EXPECT_EQ(o.alpha, in.alpha);
  ExpectArrayEq(o.slot_b, in.slot_b);
}

TEST(RoundTrip, AgentState) {
  const Participant participant(TestDomain());
  const Topic<swarm_AgentState> topic(participant, TopicName("agent"));
  Writer<swarm_AgentState> writer(topic, AgentStateQos());
  Reader<swarm_AgentState> reader(topic, AgentStateQos());
  ASSERT_TRUE(writer.WaitForReaders(1, kTimeout));

  swarm_AgentState in{};
  in.agent_id = 99;
  in.tick = 77;
  in.t = 7.7;
  in.epoch = 3;
  Fill(in.p, -5.0);
  in.theta = 0.1;
  in.phi = 0.2;
  in.v = 0.3;
  in.omega = 0.4;
  in.u = 0.5;
  in.e_l = 0.6;
  in.e_theta = 0.7;
  in.pos_err = 0.8;
  in.mode = 2;
  in.detected = true;
  writer.Write(in);

  const std::vector<swarm_AgentState> out = TakeN(reader, participant, 1);
  ASSERT_EQ(out.size(), 1u);
  const swarm_AgentState& o = out[0];
  EXPECT_EQ(o.agent_id, in.agent_id);
  EXPECT_EQ(o.tick, in.tick);
  EXPECT_EQ(o.t, in.t);
  EXPECT_EQ(o.epoch, in.epoch);
  ExpectArrayEq(o.p, in.p);
  EXPECT_EQ(o.theta, in.theta);
  EXPECT_EQ(o.phi, in.phi);
  EXPECT_EQ(o.v, in.v);
  EXPECT_EQ(o.omega, in.omega);
  EXPECT_EQ(o.u, in.u);
  EXPECT_EQ(o.e_l, in.e_l);
  EXPECT_EQ(o.e_theta, in.e_theta);
  EXPECT_EQ(o.pos_err, in.pos_err);
  EXPECT_EQ(o.mode, in.mode);
  EXPECT_EQ(o.detected, in.detected);
}

TEST(RoundTrip, TargetState) {
  const Participant participant(TestDomain());
  const Topic<swarm_TargetState> topic(participant, TopicName("target"));
  const Qos qos = TargetStateQos(RunClock::kRealtime);
  Writer<swarm_TargetState> writer(topic, qos);
  Reader<swarm_TargetState> reader(topic, qos);
  ASSERT_TRUE(writer.WaitForReaders(1, kTimeout));

  swarm_TargetState in{};
  in.tick = 5;
  in.t = 0.05;
  Fill(in.p, 100.0);
  in.heading = -2.0;
  in.speed = 1.5;
  in.omega = 0.01;
  writer.Write(in);

  const std::vector<swarm_TargetState> out = TakeN(reader, participant, 1);
  ASSERT_EQ(out.size(), 1u);
  EXPECT_EQ(out[0].tick, in.tick);
  EXPECT_EQ(out[0].t, in.t);
  ExpectArrayEq(out[0].p, in.p);
  EXPECT_EQ(out[0].heading, in.heading);
  EXPECT_EQ(out[0].speed, in.speed);
  EXPECT_EQ(out[0].omega, in.omega);
}

TEST(RoundTrip, ReshapeRequestWithManySlots) {
  const Participant participant(TestDomain());
  const Topic<swarm_ReshapeRequest> topic(participant, TopicName("reshape"));
  Writer<swarm_ReshapeRequest> writer(topic, CommandQos());
  Reader<swarm_ReshapeRequest> reader(topic, CommandQos());
  ASSERT_TRUE(writer.WaitForReaders(1, kTimeout));

  // Larger than one UDP datagram's payload, to exercise fragmentation.
  std::vector<swarm_SlotSpec> slots;
  for (int i = 0; i < 5000; ++i) slots.push_back({1.5 + i, 0.25 * i, -0.5 * i});
  swarm_ReshapeRequest in{};
  in.header.request_id = 1ull << 40;
  in.header.client_id = 0xdeadbeef;
  CopyBounded(in.formation, "polygon", "ReshapeRequest.formation");
  in.at_tick = -1;
  in.slots._buffer = slots.data();
  in.slots._length = in.slots._maximum = static_cast<uint32_t>(slots.size());
  writer.Write(in);

  WaitSet waitset(participant);
  waitset.Attach(reader);
  ASSERT_GT(waitset.Wait(kTimeout), 0);
  std::vector<swarm_SlotSpec> got;
  std::string name;
  swarm_RequestHeader header{};
  int64_t at_tick = 0;
  const uint32_t n = reader.TakeEach([&](const swarm_ReshapeRequest& r, const dds_sample_info_t&) {
    got.assign(r.slots._buffer, r.slots._buffer + r.slots._length);  // copy out of the loan
    name = std::string(BoundedView(r.formation));
    header = r.header;
    at_tick = r.at_tick;
  });
  EXPECT_EQ(n, 1u);
  EXPECT_EQ(name, "polygon");
  EXPECT_EQ(header.request_id, in.header.request_id);
  EXPECT_EQ(header.client_id, in.header.client_id);
  EXPECT_EQ(at_tick, -1);
  ASSERT_EQ(got.size(), slots.size());
  for (std::size_t i = 0; i < got.size(); ++i) {
    EXPECT_EQ(got[i].d, slots[i].d);
    EXPECT_EQ(got[i].alpha, slots[i].alpha);
    EXPECT_EQ(got[i].z, slots[i].z);
  }
}

TEST(RoundTrip, CommandAck) {
  const Participant participant(TestDomain());
  const Topic<swarm_CommandAck> topic(participant, TopicName("ack"));
  Writer<swarm_CommandAck> writer(topic, CommandQos());
  Reader<swarm_CommandAck> reader(topic, CommandQos());
  ASSERT_TRUE(writer.WaitForReaders(1, kTimeout));

  std::string reason = "";
  std::string payload = R"({"agents":[{"id":1,"alive":true}]})";
  swarm_CommandAck in{};
  in.header.request_id = 9;
  in.header.client_id = 3;
  in.accepted = true;
  in.reason = reason.data();
  in.payload = payload.data();
  writer.Write(in);
  ASSERT_TRUE(writer.WaitForAcks(kTimeout));

  WaitSet waitset(participant);
  waitset.Attach(reader);
  ASSERT_GT(waitset.Wait(kTimeout), 0);
  std::vector<std::string> got;
  reader.TakeEach([&](const swarm_CommandAck& a, const dds_sample_info_t&) {
    EXPECT_EQ(a.header.request_id, 9u);
    EXPECT_EQ(a.header.client_id, 3u);
    EXPECT_TRUE(a.accepted);
    got.push_back(a.reason);
    got.push_back(a.payload);
  });
  ASSERT_EQ(got.size(), 2u);
  EXPECT_EQ(got[0], "");
  EXPECT_EQ(got[1], payload);
}

TEST(RoundTrip, LoanIsReturnedWhenCallbackThrows) {
  const Participant participant(TestDomain());
  const Topic<swarm_CommandAck> topic(participant, TopicName("ackthrow"));
  Writer<swarm_CommandAck> writer(topic, CommandQos());
  Reader<swarm_CommandAck> reader(topic, CommandQos());
  std::string empty;
  swarm_CommandAck in{};
  in.reason = empty.data();
  in.payload = empty.data();
  for (int round = 0; round < 3; ++round) {
    in.header.request_id = static_cast<uint64_t>(round);
    writer.Write(in);
    EXPECT_THROW(reader.TakeEach([](const swarm_CommandAck&, const dds_sample_info_t&) {
      throw std::runtime_error("boom");
    }),
                 std::runtime_error);
  }
  // A loan not returned would make the next take fail or leak (ASan).
  writer.Write(in);
  EXPECT_EQ(reader.TakeEach([](const swarm_CommandAck&, const dds_sample_info_t&) {}), 1u);
}

// ---------------------------------------------------------------------------------------
// The request/acknowledge pattern

// Serves `inbox` and lets the clients take their answers until `done` or the timeout.
template <class Request, class Handler, class Done>
void Converse(RequestServer& server, RequestInbox<Request>& inbox, Handler&& handle,
              std::vector<RequestClient*> clients, std::map<uint64_t, CommandAnswer>& answers,
              Done&& done) {
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(10);
  while (!done() && std::chrono::steady_clock::now() < deadline) {
    server.Serve(inbox, handle);
    for (RequestClient* c : clients) {
      c->ResendDue();
      c->TakeAnswers([&](uint64_t id, const CommandAnswer& a) {
        answers[(uint64_t{c->ClientId()} << 32) | id] = a;
      });
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
}

TEST(Requests, CarriedOutOnceAnsweredToTheirClientResendsGetTheSameAnswer) {
  const Participant participant(TestDomain());
  const std::string acks = TopicName("acks");
  RequestServer server(participant, acks);
  RequestInbox<swarm_GuideRequest> inbox(participant, TopicName("guide"));
  RequestOutbox<swarm_GuideRequest> outbox(participant, TopicName("guide"));
  RequestClient a(participant, std::chrono::milliseconds(20), 77, acks);
  RequestClient b(participant, std::chrono::milliseconds(20), 78, acks);
  ASSERT_TRUE(outbox.writer().WaitForReaders(1, kTimeout));
  ASSERT_TRUE(a.ack_reader().WaitForWriters(1, kTimeout));

  swarm_GuideRequest guide{};
  guide.speed = 2.0;
  guide.omega = 0.1;
  // Both clients' first request has request id 1: the ledger tells them apart.
  const uint64_t id_a = a.Send(outbox, guide);
  guide.speed = 3.0;
  const uint64_t id_b = b.Send(outbox, guide);
  EXPECT_EQ(id_a, 1u);
  EXPECT_EQ(id_b, 1u);
  std::map<uint32_t, int> handled;  // by client
  std::map<uint64_t, CommandAnswer> answers;
  auto handle = [&](const swarm_GuideRequest& r) {
    ++handled[r.header.client_id];
    server.Answer(r.header, {true, "", "speed " + std::to_string(static_cast<int>(r.speed))});
  };
  Converse(server, inbox, handle, {&a, &b}, answers, [&] { return answers.size() == 2; });
  ASSERT_EQ(answers.size(), 2u);
  EXPECT_EQ(answers[(77ull << 32) | 1].payload, "speed 2");
  EXPECT_EQ(answers[(78ull << 32) | 1].payload, "speed 3");
  EXPECT_FALSE(a.Pending(id_a));

  // A resend of an answered request (a client that missed the ack) gets the first answer
  // again, and is not carried out twice.
  const Topic<swarm_CommandAck> ack_topic(participant, acks);
  Reader<swarm_CommandAck> raw(ack_topic, CommandQos());
  ASSERT_TRUE(raw.WaitForWriters(1, kTimeout));
  swarm_GuideRequest resend{};
  resend.header = {77, 1};
  resend.speed = 9.0;
  outbox.writer().Write(resend);
  std::vector<std::string> reacked;
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(10);
  while (reacked.empty() && std::chrono::steady_clock::now() < deadline) {
    server.Serve(inbox, handle);
    raw.TakeEach([&](const swarm_CommandAck& ack, const dds_sample_info_t&) {
      if (ack.header.client_id == 77 && ack.header.request_id == 1) reacked.push_back(ack.payload);
    });
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  EXPECT_EQ(reacked, std::vector<std::string>{"speed 2"});
  EXPECT_EQ(handled[77], 1);
  EXPECT_EQ(handled[78], 1);
}

TEST(Requests, AnAnswerMayComeLaterAndResendsMeanwhileAreIgnored) {
  const Participant participant(TestDomain());
  const std::string acks = TopicName("acks_later");
  RequestServer server(participant, acks);
  RequestInbox<swarm_StopRequest> inbox(participant, TopicName("stop"));
  RequestOutbox<swarm_StopRequest> outbox(participant, TopicName("stop"));
  RequestClient client(participant, std::chrono::milliseconds(20), 5, acks);
  ASSERT_TRUE(outbox.writer().WaitForReaders(1, kTimeout));
  ASSERT_TRUE(client.ack_reader().WaitForWriters(1, kTimeout));

  const uint64_t id = client.Send(outbox, swarm_StopRequest{});
  int handled = 0;
  std::optional<swarm_RequestHeader> held;
  std::map<uint64_t, CommandAnswer> answers;
  auto hold = [&](const swarm_StopRequest& r) {
    ++handled;
    held = r.header;
  };
  // Resent for 300 ms while the server holds it: handled once.
  const auto until = std::chrono::steady_clock::now() + std::chrono::milliseconds(300);
  Converse(server, inbox, hold, {&client}, answers,
           [&] { return std::chrono::steady_clock::now() > until; });
  EXPECT_EQ(handled, 1);
  EXPECT_TRUE(answers.empty());
  EXPECT_TRUE(client.Pending(id));
  ASSERT_TRUE(held);
  server.Answer(*held, {false, "not now", ""});
  Converse(server, inbox, hold, {&client}, answers, [&] { return !answers.empty(); });
  ASSERT_EQ(answers.size(), 1u);
  EXPECT_FALSE(answers.begin()->second.accepted);
  EXPECT_EQ(answers.begin()->second.reason, "not now");
  EXPECT_EQ(handled, 1);
}

// A client that gave up on a request forgets it: its answer, should one come, is not
// reported, and the request is not resent (its outbox may be gone).
TEST(Requests, AForgottenRequestIsNeitherResentNorAnswered) {
  const Participant participant(TestDomain());
  const std::string acks = TopicName("acks_forget");
  RequestServer server(participant, acks);
  RequestInbox<swarm_StopRequest> inbox(participant, TopicName("stop_forget"));
  RequestClient client(participant, std::chrono::milliseconds(1), 6, acks);
  std::optional<swarm_RequestHeader> held;
  int handled = 0;
  {
    RequestOutbox<swarm_StopRequest> outbox(participant, TopicName("stop_forget"));
    ASSERT_TRUE(outbox.writer().WaitForReaders(1, kTimeout));
    ASSERT_TRUE(client.ack_reader().WaitForWriters(1, kTimeout));
    const uint64_t id = client.Send(outbox, swarm_StopRequest{});
    const auto until = std::chrono::steady_clock::now() + std::chrono::nanoseconds(kTimeout);
    while (!held && std::chrono::steady_clock::now() < until) {
      server.Serve(inbox, [&](const swarm_StopRequest& r) {
        ++handled;
        held = r.header;
      });
      std::this_thread::sleep_for(std::chrono::milliseconds(5));
    }
    ASSERT_TRUE(held);
    client.Forget(id);
    EXPECT_FALSE(client.Pending(id));
  }  // the outbox goes: a resend now would write through a dangling writer
  std::this_thread::sleep_for(std::chrono::milliseconds(5));
  client.ResendDue();
  server.Answer(*held, {true, "", ""});
  int answered = 0;
  const auto until = std::chrono::steady_clock::now() + std::chrono::milliseconds(200);
  while (std::chrono::steady_clock::now() < until) {
    client.TakeAnswers([&](uint64_t, const CommandAnswer&) { ++answered; });
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  EXPECT_EQ(answered, 0);
  EXPECT_EQ(handled, 1);
}

// Lockstep needs every tick, in order: the reliable stream profile delivers a burst of
// ticks to a reader that only takes afterwards.
TEST(RoundTrip, ReliableStreamKeepsEveryTickInOrder) {
  const Participant participant(TestDomain());
  const Topic<swarm_LeaderState> topic(participant, TopicName("burst"));
  const Qos qos = LeaderStateQos(RunClock::kLockstep);
  Writer<swarm_LeaderState> writer(topic, qos);
  Reader<swarm_LeaderState> reader(topic, qos);
  ASSERT_TRUE(writer.WaitForReaders(1, kTimeout));
  const uint64_t count = static_cast<uint64_t>(kReliableStreamDepth);
  for (uint64_t k = 1; k <= count; ++k) {
    swarm_LeaderState s{};
    s.tick = k;
    writer.Write(s);
  }
  const std::vector<swarm_LeaderState> out = TakeN(reader, participant, count);
  for (std::size_t i = 0; i < out.size(); ++i) EXPECT_EQ(out[i].tick, i + 1);
}

// ---------------------------------------------------------------------------------------
// Keys, filters, durability

swarm_FormationSlot Slot(uint32_t agent_id, uint32_t epoch) {
  swarm_FormationSlot slot{};
  slot.agent_id = agent_id;
  slot.epoch = epoch;
  CopyBounded(slot.formation, "line", "FormationSlot.formation");
  slot.d = static_cast<double>(agent_id);
  return slot;
}

TEST(KeyFilter, ReaderGetsOnlyItsOwnAgent) {
  const Participant participant(TestDomain());
  const std::string name = TopicName("filter");
  const Topic<swarm_FormationSlot> all(participant, name);
  const Topic<swarm_FormationSlot> mine(participant, AgentIdFilter{2}, name);
  EXPECT_FALSE(all.Filtered());
  EXPECT_TRUE(mine.Filtered());
  Writer<swarm_FormationSlot> writer(all, SlotQos());
  Reader<swarm_FormationSlot> own_reader(mine, SlotQos());
  Reader<swarm_FormationSlot> all_reader(all, SlotQos());
  ASSERT_TRUE(writer.WaitForReaders(2, kTimeout));

  for (uint32_t id = 1; id <= 3; ++id) writer.Write(Slot(id, 1));
  const std::vector<swarm_FormationSlot> every = TakeN(all_reader, participant, 3);
  EXPECT_EQ(every.size(), 3u);

  const std::vector<swarm_FormationSlot> own = TakeN(own_reader, participant, 1);
  ASSERT_EQ(own.size(), 1u);
  EXPECT_EQ(own[0].agent_id, 2u);
  std::vector<swarm_FormationSlot> rest;
  EXPECT_EQ(own_reader.Take(rest), 0u);
}

TEST(KeyFilter, WriterOnFilteredTopicIsRefused) {
  const Participant participant(TestDomain());
  const Topic<swarm_FormationSlot> mine(participant, AgentIdFilter{2}, TopicName("fw"));
  EXPECT_THROW(Writer<swarm_FormationSlot>(mine, SlotQos()), std::logic_error);
}

TEST(KeyFilter, SurvivesMovingTheTopic) {
  const Participant participant(TestDomain());
  const std::string name = TopicName("filtermove");
  const Topic<swarm_AgentState> all(participant, name);
  Topic<swarm_AgentState> filtered(participant, AgentIdFilter{5}, name);
  Topic<swarm_AgentState> moved(std::move(filtered));
  Reader<swarm_AgentState> reader(moved, AgentStateQos());
  Writer<swarm_AgentState> writer(all, AgentStateQos());
  ASSERT_TRUE(writer.WaitForReaders(1, kTimeout));
  for (uint32_t id = 4; id <= 6; ++id) {
    swarm_AgentState s{};
    s.agent_id = id;
    writer.Write(s);
  }
  const std::vector<swarm_AgentState> out = TakeN(reader, participant, 1);
  ASSERT_EQ(out.size(), 1u);
  EXPECT_EQ(out[0].agent_id, 5u);
}

TEST(TransientLocal, LateReaderGetsLatestSlotOfItsOwnKey) {
  const Participant participant(TestDomain());
  const std::string name = TopicName("late");
  const Topic<swarm_FormationSlot> all(participant, name);
  Writer<swarm_FormationSlot> writer(all, SlotQos());
  writer.Write(Slot(1, 1));
  writer.Write(Slot(2, 1));
  writer.Write(Slot(1, 2));  // supersedes epoch 1 for agent 1 (keep-last 1 per key)

  // Created after the writes, as a restarted agent would be.
  const Topic<swarm_FormationSlot> mine(participant, AgentIdFilter{1}, name);
  Reader<swarm_FormationSlot> late(mine, SlotQos());
  const std::vector<swarm_FormationSlot> out = TakeN(late, participant, 1);
  ASSERT_EQ(out.size(), 1u);
  EXPECT_EQ(out[0].agent_id, 1u);
  EXPECT_EQ(out[0].epoch, 2u);

  Reader<swarm_FormationSlot> late_all(all, SlotQos());
  EXPECT_EQ(TakeN(late_all, participant, 2).size(), 2u);
}

// ---------------------------------------------------------------------------------------
// Waiting

TEST(Qos, RealtimeAgentStateIsBestEffortFreshest) {
  const Qos q = AgentStateQos(RunClock::kRealtime);
  dds_reliability_kind_t reliability{};
  dds_duration_t blocking = 0;
  ASSERT_TRUE(dds_qget_reliability(q.Get(), &reliability, &blocking));
  EXPECT_EQ(reliability, DDS_RELIABILITY_BEST_EFFORT);
  dds_history_kind_t history{};
  int32_t depth = 0;
  ASSERT_TRUE(dds_qget_history(q.Get(), &history, &depth));
  EXPECT_EQ(history, DDS_HISTORY_KEEP_LAST);
  EXPECT_EQ(depth, 1);
  dds_liveliness_kind_t liveliness{};
  dds_duration_t lease = 0;
  ASSERT_TRUE(dds_qget_liveliness(q.Get(), &liveliness, &lease));
  EXPECT_EQ(liveliness, DDS_LIVELINESS_MANUAL_BY_TOPIC);
}

// A domain created with an explicit config hosts the participants of its id; the
// participant counter sees the other participant (not itself); a data-available listener
// runs on new data and keeps, rather than propagates, what its callback throws.
TEST(Domain, ListenerAndParticipantCounter) {
  const uint32_t id = TestDomain();
  const Domain domain(id, std::string("file://") + DefaultCycloneConfigPath());
  EXPECT_EQ(domain.Id(), id);
  const Participant a(domain.Id(), "counter a");
  const Participant b(domain.Id(), "counter b");
  ParticipantCounter counter(a);
  const auto until = std::chrono::steady_clock::now() + std::chrono::seconds(10);
  uint32_t seen = 0;
  while ((seen = counter.RemoteAlive()) < 1 && std::chrono::steady_clock::now() < until) {
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
  EXPECT_GE(seen, 1u);  // b (and any other test's participant in the domain), never a

  const Topic<swarm_LeaderState> topic(a, TopicName("listener"));
  Writer<swarm_LeaderState> writer(topic, StreamQos(Delivery::kReliable));
  Reader<swarm_LeaderState> reader(topic, StreamQos(Delivery::kReliable));
  ASSERT_TRUE(writer.WaitForReaders(1, kTimeout));
  std::mutex mutex;
  std::vector<uint64_t> ticks;
  {
    DataAvailableListener listener(reader.Handle(), [&] {
      std::lock_guard<std::mutex> lock(mutex);
      std::vector<swarm_LeaderState> got;
      reader.Take(got);
      for (const auto& s : got) ticks.push_back(s.tick);
      if (ticks.size() >= 3) throw std::runtime_error("enough");
    });
    for (uint64_t k = 1; k <= 3; ++k) {
      swarm_LeaderState s{};
      s.tick = k;
      writer.Write(s);
    }
    const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(10);
    while (!listener.Failed() && std::chrono::steady_clock::now() < deadline) {
      std::this_thread::sleep_for(std::chrono::milliseconds(10));
    }
    EXPECT_TRUE(listener.Failed());
    EXPECT_EQ(listener.FailureMessage(), "enough");
  }
  std::lock_guard<std::mutex> lock(mutex);
  EXPECT_EQ(ticks, (std::vector<uint64_t>{1, 2, 3}));
}

// What the agents' start waits on (agent_main.cpp WaitForFirstSlot): the participant of
// the writer a sample came from, and whether a writer has a matched reader in a given
// participant (and not merely some reader).
TEST(Matching, WritersAndReadersNameTheirPeersParticipants) {
  const uint32_t id = TestDomain();
  const Participant agent(id, "matching agent");
  const Participant coordinator(id, "matching coordinator");
  const Participant other(id, "matching other");
  const Topic<swarm_FormationSlot> slot_at_coordinator(coordinator, TopicName("mslot"));
  const Topic<swarm_FormationSlot> slot_at_agent(agent, TopicName("mslot"));
  const Topic<swarm_AgentState> state_at_agent(agent, TopicName("mstate"));
  const Topic<swarm_AgentState> state_at_coordinator(coordinator, TopicName("mstate"));
  const Topic<swarm_AgentState> state_at_other(other, TopicName("mstate"));

  Writer<swarm_AgentState> state_writer(state_at_agent, AgentStateQos(RunClock::kRealtime));
  Reader<swarm_AgentState> other_reader(state_at_other, AgentStateQos(RunClock::kRealtime));
  ASSERT_TRUE(state_writer.WaitForReaders(1, kTimeout));
  EXPECT_TRUE(state_writer.HasMatchedReaderIn(other.Guid()));
  EXPECT_FALSE(state_writer.HasMatchedReaderIn(coordinator.Guid())) << "some reader is not it";
  EXPECT_FALSE(state_writer.HasMatchedReaderIn(agent.Guid()));

  Writer<swarm_FormationSlot> slot_writer(slot_at_coordinator, SlotQos());
  Reader<swarm_FormationSlot> slot_reader(slot_at_agent, SlotQos());
  ASSERT_TRUE(slot_writer.WaitForReaders(1, kTimeout));
  swarm_FormationSlot slot{};
  slot.agent_id = 1;
  slot_writer.Write(slot);
  std::optional<dds_guid_t> source;
  const dds_time_t deadline = dds_time() + kTimeout;
  while (!source && dds_time() < deadline) {
    slot_reader.TakeEach([&](const swarm_FormationSlot&, const dds_sample_info_t& info) {
      source = slot_reader.MatchedWriterParticipant(info.publication_handle);
    });
    dds_sleepfor(DDS_MSECS(10));
  }
  ASSERT_TRUE(source.has_value());
  EXPECT_EQ(std::memcmp(source->v, coordinator.Guid().v, sizeof source->v), 0);

  Reader<swarm_AgentState> recorder(state_at_coordinator, AgentStateQos(RunClock::kRealtime));
  ASSERT_TRUE(state_writer.WaitForReaders(2, kTimeout));
  EXPECT_TRUE(state_writer.HasMatchedReaderIn(*source));
}

TEST(WaitSet, TimesOutAndWakesOnGuard) {
  const Participant participant(TestDomain());
  GuardCondition guard(participant);
  WaitSet waitset(participant);
  waitset.Attach(guard);
  EXPECT_EQ(waitset.Wait(DDS_MSECS(20)), 0);
  EXPECT_FALSE(guard.Triggered());
  guard.Trigger();
  std::vector<dds_attach_t> triggered;
  EXPECT_EQ(waitset.Wait(kTimeout, triggered), 1);
  ASSERT_EQ(triggered.size(), 1u);
  EXPECT_EQ(triggered[0], guard.Handle());
  EXPECT_TRUE(guard.Triggered());
  guard.Reset();
  EXPECT_EQ(waitset.Wait(DDS_MSECS(20)), 0);
}

TEST(WaitSet, ReportsTheReaderWithData) {
  const Participant participant(TestDomain());
  const Topic<swarm_TargetState> topic(participant, TopicName("wsreader"));
  const Qos qos = TargetStateQos(RunClock::kLockstep);
  Writer<swarm_TargetState> writer(topic, qos);
  Reader<swarm_TargetState> reader(topic, qos);
  GuardCondition guard(participant);
  WaitSet waitset(participant);
  waitset.Attach(reader);
  waitset.Attach(guard, 42);
  EXPECT_EQ(waitset.Wait(DDS_MSECS(20)), 0);
  writer.Write(swarm_TargetState{});
  std::vector<dds_attach_t> triggered;
  EXPECT_EQ(waitset.Wait(kTimeout, triggered), 1);
  ASSERT_EQ(triggered.size(), 1u);
  EXPECT_EQ(triggered[0], reader.Handle());
  std::vector<swarm_TargetState> out;
  EXPECT_EQ(reader.Take(out), 1u);
  EXPECT_EQ(waitset.Wait(DDS_MSECS(20)), 0);  // condition cleared by the take
}

TEST(SignalWatcher, SignalTriggersGuardAndStopFlag) {
  SignalWatcher signals;
  EXPECT_THROW(SignalWatcher(), std::logic_error);
  const Participant participant(TestDomain());
  GuardCondition stop(participant);
  WaitSet waitset(participant);
  waitset.Attach(stop);
  signals.WakeOnSignal(stop);
  EXPECT_FALSE(signals.StopRequested());
  ASSERT_EQ(::kill(::getpid(), SIGTERM), 0);
  EXPECT_EQ(waitset.Wait(kTimeout), 1);
  EXPECT_TRUE(signals.StopRequested());
  EXPECT_EQ(signals.Signal(), SIGTERM);
  EXPECT_TRUE(stop.Triggered());
}

TEST(SignalWatcher, GuardRegisteredAfterSignalIsTriggeredAtOnce) {
  SignalWatcher signals;
  ASSERT_EQ(::kill(::getpid(), SIGINT), 0);
  const dds_time_t deadline = dds_time() + kTimeout;
  while (!signals.StopRequested() && dds_time() < deadline) dds_sleepfor(DDS_MSECS(1));
  ASSERT_TRUE(signals.StopRequested());
  const Participant participant(TestDomain());
  GuardCondition stop(participant);
  signals.WakeOnSignal(stop);
  EXPECT_TRUE(stop.Triggered());
}

// ---------------------------------------------------------------------------------------
// Across processes, over the loopback config

// Not run directly: the child half of CrossProcess.ReliableStreamAndLiveliness.
TEST(ChildProcess, PublishAndStayAlive) {
  if (std::getenv("SWARM_DDS_TEST_TOPIC_SUFFIX") == nullptr) {
    GTEST_SKIP() << "only run as the child of CrossProcess.ReliableStreamAndLiveliness";
  }
  const Participant participant(TestDomain());
  const Topic<swarm_LeaderState> leader_topic(participant, TopicName("xleader"));
  const Topic<swarm_AgentState> agent_topic(participant, TopicName("xagent"));
  Writer<swarm_LeaderState> leader(leader_topic, LeaderStateQos(RunClock::kLockstep));
  Writer<swarm_AgentState> agent(agent_topic, AgentStateQos());
  ASSERT_TRUE(leader.WaitForReaders(1, kTimeout));
  ASSERT_TRUE(agent.WaitForReaders(1, kTimeout));
  for (uint64_t k = 1; k <= 100; ++k) {
    swarm_LeaderState s{};
    s.tick = k;
    s.t = 0.01 * static_cast<double>(k);
    leader.Write(s);
  }
  ASSERT_TRUE(leader.WaitForAcks(kTimeout));
  // Writes keep manual-by-topic liveliness up; then assertions alone must do it (an agent
  // waiting for a lockstep tick). The parent kills us by pid during the second phase.
  swarm_AgentState state{};
  state.agent_id = 1;
  for (int i = 0; i < 30; ++i) {
    state.tick = static_cast<uint64_t>(i);
    agent.Write(state);
    dds_sleepfor(DDS_MSECS(50));
  }
  const dds_time_t end = dds_time() + DDS_SECS(30);
  while (dds_time() < end) {
    agent.AssertLiveliness();
    dds_sleepfor(DDS_MSECS(300));
  }
}

class ChildProcess {
 public:
  ChildProcess(const std::string& filter, uint32_t domain, const std::string& topic_suffix) {
    const std::string self = "/proc/self/exe";
    std::vector<std::string> args = {self, "--gtest_filter=" + filter};
    std::vector<std::string> env_strings;
    for (char** e = environ; *e != nullptr; ++e) {
      const std::string entry = *e;
      if (entry.rfind("SWARM_DDS_TEST_", 0) != 0) env_strings.push_back(entry);
    }
    env_strings.push_back("SWARM_DDS_TEST_DOMAIN=" + std::to_string(domain));
    env_strings.push_back("SWARM_DDS_TEST_TOPIC_SUFFIX=" + topic_suffix);
    std::vector<char*> argv;
    for (std::string& a : args) argv.push_back(a.data());
    argv.push_back(nullptr);
    std::vector<char*> envp;
    for (std::string& e : env_strings) envp.push_back(e.data());
    envp.push_back(nullptr);
    const int rc = ::posix_spawn(&pid_, self.c_str(), nullptr, nullptr, argv.data(), envp.data());
    if (rc != 0) pid_ = -1;
  }
  ~ChildProcess() { Kill(); }
  ChildProcess(const ChildProcess&) = delete;
  ChildProcess& operator=(const ChildProcess&) = delete;

  pid_t pid() const { return pid_; }
  void Kill() {
    if (pid_ <= 0) return;
    ::kill(pid_, SIGKILL);
    int status = 0;
    ::waitpid(pid_, &status, 0);
    pid_ = -1;
  }

 private:
  pid_t pid_ = -1;
};

TEST(CrossProcess, ReliableStreamAndLiveliness) {
  const uint32_t domain = TestDomain();
  const std::string suffix = "_" + std::to_string(::getpid());
  const Participant participant(domain);
  const Topic<swarm_LeaderState> leader_topic(participant, TopicName("xleader"));
  const Topic<swarm_AgentState> agent_topic(participant, TopicName("xagent"));
  Reader<swarm_LeaderState> leader(leader_topic, LeaderStateQos(RunClock::kLockstep));
  Reader<swarm_AgentState> agent(agent_topic, AgentStateQos());

  ChildProcess child("ChildProcess.PublishAndStayAlive", domain, suffix);
  ASSERT_GT(child.pid(), 0) << "posix_spawn failed";
  ASSERT_TRUE(leader.WaitForWriters(1, kTimeout));
  ASSERT_TRUE(agent.WaitForWriters(1, kTimeout));
  const std::vector<swarm_LeaderState> ticks = TakeN(leader, participant, 100);
  for (std::size_t i = 0; i < ticks.size(); ++i) EXPECT_EQ(ticks[i].tick, i + 1);

  // The agent's writer must stay alive across its write phase and its assert-only phase.
  std::vector<swarm_AgentState> states;
  const dds_time_t watch_end = dds_time() + DDS_MSECS(4000);
  uint32_t lost = 0;
  while (dds_time() < watch_end) {
    const dds_liveliness_changed_status_t status = agent.LivelinessChanged();
    if (status.alive_count != 1) ++lost;
    agent.Take(states);
    dds_sleepfor(DDS_MSECS(20));
  }
  EXPECT_EQ(lost, 0u) << "AgentState writer seen not alive while writing/asserting";
  EXPECT_EQ(leader.LivelinessChanged().alive_count, 1u);

  // SIGKILL: no goodbye message; only the 1 s liveliness leases can tell, automatic
  // (LeaderState) and manual-by-topic (AgentState) alike.
  const dds_time_t killed_at = dds_time();
  ASSERT_EQ(::kill(child.pid(), SIGKILL), 0);
  dds_time_t leader_lost_at = 0;
  dds_time_t agent_lost_at = 0;
  while (dds_time() - killed_at < DDS_SECS(5) && (leader_lost_at == 0 || agent_lost_at == 0)) {
    if (leader_lost_at == 0 && leader.LivelinessChanged().alive_count == 0) {
      leader_lost_at = dds_time();
    }
    if (agent_lost_at == 0 && agent.LivelinessChanged().alive_count == 0) {
      agent_lost_at = dds_time();
    }
    dds_sleepfor(DDS_MSECS(10));
  }
  child.Kill();
  ASSERT_NE(leader_lost_at, 0) << "LeaderState liveliness loss not noticed within 5 s";
  ASSERT_NE(agent_lost_at, 0) << "AgentState liveliness loss not noticed within 5 s";
  EXPECT_LT(static_cast<double>(leader_lost_at - killed_at) / 1e9, 3.0) << "lease is 1 s";
  EXPECT_LT(static_cast<double>(agent_lost_at - killed_at) / 1e9, 3.0) << "lease is 1 s";
}

// Manual-by-topic liveliness lapses when a writer neither writes nor asserts (the
// contract AgentStateQos imposes on agents), and comes back with the next write.
TEST(Liveliness, AgentStateLapsesWithoutWritesOrAssertions) {
  const Participant participant(TestDomain());
  const Topic<swarm_AgentState> topic(participant, TopicName("lapse"));
  Writer<swarm_AgentState> writer(topic, AgentStateQos());
  Reader<swarm_AgentState> reader(topic, AgentStateQos());
  ASSERT_TRUE(writer.WaitForReaders(1, kTimeout));
  writer.Write(swarm_AgentState{});
  EXPECT_EQ(reader.LivelinessChanged().alive_count, 1u);
  const dds_time_t deadline = dds_time() + DDS_SECS(3);
  while (reader.LivelinessChanged().alive_count != 0 && dds_time() < deadline) {
    dds_sleepfor(DDS_MSECS(20));
  }
  EXPECT_EQ(reader.LivelinessChanged().alive_count, 0u);
  // A write revives it. (dds_assert_liveliness does too for remote readers, see
  // CrossProcess; in Cyclone 0.10.2 it does not revive a lapsed writer for a reader in
  // the same process.)
  writer.Write(swarm_AgentState{});
  const dds_time_t back = dds_time() + DDS_SECS(1);
  while (reader.LivelinessChanged().alive_count != 1 && dds_time() < back) {
    dds_sleepfor(DDS_MSECS(5));
  }
  EXPECT_EQ(reader.LivelinessChanged().alive_count, 1u);
}

}  // namespace
}  // namespace swarm::dds
