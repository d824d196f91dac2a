// The two runners cannot diverge: swarm-sim's Simulation and a hand-driven set of agent
// cores fed as the lockstep distributed run feeds them (the leader's snapshots and epochs
// through LeaderState, the coordinator's slots through FormationSlot, each agent's report
// through AgentState and back as the coordinator's recorder reads it) give the same rows
// bit for bit, 2D and 3D, across reshapes, with a disturbance and with surveillance
// detection; and the recorder writes the same files from both. No DDS is started: only
// the wire conversions are used.

#include <gtest/gtest.h>
#include <unistd.h>

#include <algorithm>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "agent/setup/agent_factory.h"
#include "config/scenario/scenario_loader.h"
#include "idl/wire.h"
#include "sim/record/run_recorder.h"
#include "sim/runner/simulation.h"
#include "tests/support/scenarios.h"

namespace swarm {
namespace {

namespace fs = std::filesystem;

Scenario Load(const std::string& name) { return test_support::LoadConfigScenario(name); }

// Bitwise equality of doubles (a NaN equals the same NaN).
bool Same(double a, double b) { return std::memcmp(&a, &b, sizeof a) == 0; }

::testing::AssertionResult SameReport(const AgentTickReport& a, const AgentTickReport& b) {
  std::ostringstream why;
  auto check = [&why](const char* field, double x, double y) {
    if (!Same(x, y)) why << field << ": " << x << " vs " << y << "; ";
  };
  if (a.id != b.id) why << "id " << a.id << " vs " << b.id << "; ";
  if (a.model != b.model) why << "model differs; ";
  if (a.epoch != b.epoch) why << "epoch " << a.epoch << " vs " << b.epoch << "; ";
  check("x", a.state.x, b.state.x);
  check("y", a.state.y, b.state.y);
  check("theta", a.state.theta, b.state.theta);
  check("v", a.state.v, b.state.v);
  check("omega", a.control.input.omega, b.control.input.omega);
  check("u", a.control.input.u, b.control.input.u);
  check("e_l", a.control.errors.e_l, b.control.errors.e_l);
  check("e_theta", a.control.errors.e_theta, b.control.errors.e_theta);
  check("pos_err", a.control.pos_err, b.control.pos_err);
  if (a.control.mode != b.control.mode) why << "mode differs; ";
  if (a.control.saturated != b.control.saturated) why << "saturated differs; ";
  if (a.detected != b.detected) why << "detected differs; ";
  check("x3", a.state_3d.x, b.state_3d.x);
  check("y3", a.state_3d.y, b.state_3d.y);
  check("z3", a.state_3d.z, b.state_3d.z);
  check("theta3", a.state_3d.theta, b.state_3d.theta);
  check("phi3", a.state_3d.phi, b.state_3d.phi);
  check("v3", a.state_3d.v, b.state_3d.v);
  check("omega3", a.control_3d.input.omega, b.control_3d.input.omega);
  check("tau3", a.control_3d.input.tau, b.control_3d.input.tau);
  check("u3", a.control_3d.input.u, b.control_3d.input.u);
  for (int i = 0; i < 3; ++i) check("E", a.control_3d.E[i], b.control_3d.E[i]);
  check("pos_err3", a.control_3d.pos_err, b.control_3d.pos_err);
  if (a.control_3d.mode != b.control_3d.mode) why << "3D mode differs; ";
  if (a.control_3d.saturated != b.control_3d.saturated) why << "3D saturated differs; ";
  if (why.str().empty()) return ::testing::AssertionSuccess();
  return ::testing::AssertionFailure() << why.str();
}

// What one tick of a run produced: the leaders and every agent's row.
struct TickRows {
  LeaderSnapshot leaders;
  std::vector<AgentTickReport> agents;
};

std::vector<TickRows> RunSimulation(const Scenario& sc) {
  Simulation sim(sc);
  std::vector<TickRows> rows;
  Simulation::TickObserver obs;
  obs.on_leaders = [&](const LeaderSnapshot& s) { rows.back().leaders = s; };
  obs.on_agent = [&](const AgentSample& a) { rows.back().agents.push_back(a); };
  while (!sim.done()) {
    rows.emplace_back();
    sim.Tick(obs);
  }
  return rows;
}

// The distributed lockstep run without the middleware: the leader's tick loop (t = k dt,
// the epoch of the formation in force, `stop` on the last tick), the coordinator's slots
// of each epoch, and one core per agent stepped as swarm-agent's RunLockstep steps it.
class DistributedLockstep {
 public:
  explicit DistributedLockstep(const Scenario& sc) : sc_(sc), vs_(sc.leader, sc.leader_initial) {
    for (std::size_t i = 0; i < sc.AgentCount(); ++i) {
      cores_.push_back(MakeAgentCore(sc, static_cast<int>(i) + 1));
    }
    PublishSlots(sc.formation);
  }

  // One tick k; `observations` receives what the coordinator's recorder reads back.
  TickRows Tick(long k, std::vector<wire::AgentObservation>* observations = nullptr) {
    if (next_ < sc_.reshapes.size() && sc_.TickOf(sc_.reshapes[next_].t) == k) {
      ++epoch_;
      PublishSlots(sc_.reshapes[next_++].formation);
    }
    const double t = static_cast<double>(k) * sc_.dt;
    const swarm_LeaderState s =
        wire::LeaderStateToWire(vs_.Snapshot(), static_cast<std::uint64_t>(k), t, epoch_,
                                swarm_RUN_CLOCK_LOCKSTEP, k == sc_.TickCount(), 0);
    EXPECT_FALSE(wire::ValidateLeaderState(s).has_value());
    TickRows rows;
    rows.leaders = wire::SnapshotFromWire(s);
    const VirtualLeaders3D leaders = wire::Leaders3DFromWire(s);
    for (AgentCore& core : cores_) {
      EXPECT_TRUE(core.HasSlotFor(s.epoch));
      const AgentTickReport r = core.Step(s.epoch, leaders, s.t, sc_.dt);
      rows.agents.push_back(r);
      if (observations) {
        const swarm_AgentState wire_state =
            wire::AgentStateToWire(static_cast<std::uint32_t>(core.id()), s.tick, s.t, r);
        EXPECT_FALSE(wire::ValidateAgentState(wire_state, static_cast<std::uint32_t>(cores_.size()),
                                              sc_.model)
                         .has_value());
        observations->push_back(wire::AgentStateFromWire(wire_state, sc_.model));
      }
    }
    vs_.Step(sc_.dt);
    return rows;
  }

 private:
  void PublishSlots(const Formation& f) {
    for (std::size_t i = 0; i < cores_.size(); ++i) {
      const auto id = static_cast<std::uint32_t>(i + 1);
      const swarm_FormationSlot s = wire::SlotToWire(id, epoch_, f.name, f.slots[i]);
      EXPECT_FALSE(wire::ValidateSlot(s, id, sc_.model).has_value());
      cores_[i].OfferSlot(wire::SlotFromWire(s));
    }
  }

  Scenario sc_;
  VirtualStructure vs_;
  std::vector<AgentCore> cores_;
  std::uint32_t epoch_ = 0;
  std::size_t next_ = 0;
};

// Counts of what the rows show, so that each test can assert its premise.
struct RunFacts {
  long ticks = 0;
  long detected = 0, undetected = 0;
  long polar = 0;
  std::uint32_t last_epoch = 0;
};

RunFacts ExpectSameRows(const Scenario& sc) {
  const std::vector<TickRows> sim = RunSimulation(sc);
  DistributedLockstep distributed(sc);
  RunFacts facts;
  EXPECT_EQ(sim.size(), static_cast<std::size_t>(sc.TickCount() + 1));
  for (std::size_t k = 0; k < sim.size(); ++k) {
    const TickRows d = distributed.Tick(static_cast<long>(k));
    EXPECT_EQ(d.leaders.leaders.vl1.p, sim[k].leaders.leaders.vl1.p) << "tick " << k;
    EXPECT_EQ(d.leaders.leaders.vl2.v, sim[k].leaders.leaders.vl2.v) << "tick " << k;
    EXPECT_EQ(d.leaders.vertical.z, sim[k].leaders.vertical.z) << "tick " << k;
    if (d.agents.size() != sim[k].agents.size()) {
      ADD_FAILURE() << "tick " << k << ": agent count differs";
      return facts;
    }
    for (std::size_t i = 0; i < d.agents.size(); ++i) {
      // Stop at the first divergence: the rest would only repeat it.
      if (!SameReport(sim[k].agents[i], d.agents[i])) {
        ADD_FAILURE() << "tick " << k << " agent " << i + 1 << ": "
                      << SameReport(sim[k].agents[i], d.agents[i]).message();
        return facts;
      }
      const AgentTickReport& r = d.agents[i];
      (r.detected ? facts.detected : facts.undetected) += 1;
      if (r.model == AgentModel::k2D && r.control.mode == ControlMode::kPolar) ++facts.polar;
      facts.last_epoch = r.epoch;
    }
    ++facts.ticks;
  }
  return facts;
}

TEST(RunnerEquivalenceTest, TwoDWithReshapes) {
  Scenario sc = Load("table3_transformation.yaml");
  ASSERT_EQ(sc.reshapes.size(), 2u);
  sc.duration = 3.0;
  sc.reshapes[0].t = 1.0;
  sc.reshapes[1].t = 2.0;
  const RunFacts f = ExpectSameRows(sc);
  EXPECT_EQ(f.ticks, sc.TickCount() + 1);
  EXPECT_EQ(f.last_epoch, 2u);
}

// From rest the standstill law holds the agents; a reshape while it is in force carries
// the hysteresis over (FormationController2D::Reslot) in both runners alike.
TEST(RunnerEquivalenceTest, TwoDFromRestWithAReshapeUnderThePolarLaw) {
  Scenario sc = Load("stationary_hexagon.yaml");
  sc.duration = 4.0;
  sc.reshapes = {{1.0, RegularPolygonFormation(6, 12.0, 0.4)}};
  sc.reshapes[0].formation.name = "polygon";
  const RunFacts f = ExpectSameRows(sc);
  EXPECT_GT(f.polar, 0);
  EXPECT_EQ(f.last_epoch, 1u);
}

TEST(RunnerEquivalenceTest, TwoDWithADisturbanceAndTheRobustTerm) {
  Scenario sc = Load("table1_robust.yaml");
  ASSERT_FALSE(sc.disturbance.Zero());
  ASSERT_TRUE(sc.controller.robust.enabled);
  sc.duration = 2.0;
  ExpectSameRows(sc);
}

TEST(RunnerEquivalenceTest, SurveillanceDetection) {
  Scenario sc = Load("surveillance_fig16_naive.yaml");
  ASSERT_TRUE(sc.surveillance.enabled);
  sc.duration = std::min(sc.duration, 20.0);
  const RunFacts f = ExpectSameRows(sc);
  EXPECT_GT(f.detected, 0) << "premise: the target is seen at times";
  EXPECT_GT(f.undetected, 0) << "premise: and missed at others";
}

TEST(RunnerEquivalenceTest, ThreeDWithAReshape) {
  Scenario sc = Load("climbing_two_ring.yaml");
  ASSERT_EQ(sc.model, AgentModel::k3D);
  sc.duration = 2.0;
  sc.reshapes = {{1.0, TwoRingFormation(static_cast<int>(sc.AgentCount()), 12.0, 4.0, 0.3)}};
  const RunFacts f = ExpectSameRows(sc);
  EXPECT_EQ(f.last_epoch, 1u);
}

std::string ReadFile(const fs::path& p) {
  std::ifstream in(p);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

// The files: swarm-sim's recorder fed by the Simulation, and the coordinator's recorder
// fed what comes back over AgentState (as coordinator_main's Record does), write the same
// agents.csv, leaders.csv and summary.json.
void ExpectSameFiles(const Scenario& sc) {
  const fs::path base =
      fs::temp_directory_path() / ("swarm-equiv-" + sc.name + "-" + std::to_string(::getpid()));
  {
    RunRecorder rec((base / "sim").string(), sc);
    Simulation sim(sc);
    rec.BeginFormation(0.0, sc.formation);
    while (!sim.done()) {
      const long tick = sim.tick();
      const double t = sim.time();
      Simulation::TickObserver obs;
      obs.on_formation = [&](const Formation& f) { rec.BeginFormation(t, f); };
      obs.on_leaders = [&](const LeaderSnapshot& s) { rec.RecordLeaders(tick, t, s); };
      obs.on_agent = [&](const AgentSample& a) { rec.RecordAgent(tick, t, a); };
      sim.Tick(obs);
    }
    rec.Finish(0.0);
  }
  {
    RunRecorder rec((base / "dist").string(), sc);
    DistributedLockstep distributed(sc);
    rec.BeginFormation(0.0, sc.formation);
    std::size_t next = 0;
    for (long k = 0; k <= sc.TickCount(); ++k) {
      const double t = static_cast<double>(k) * sc.dt;
      if (next < sc.reshapes.size() && sc.TickOf(sc.reshapes[next].t) == k) {
        rec.BeginFormation(t, sc.reshapes[next++].formation);
      }
      std::vector<wire::AgentObservation> obs;
      const TickRows rows = distributed.Tick(k, &obs);
      rec.RecordLeaders(k, t, rows.leaders);
      for (const wire::AgentObservation& o : obs) rec.RecordAgent(k, o.t, o.report);
    }
    rec.Finish(0.0);
  }
  for (const char* file : {"agents.csv", "leaders.csv", "summary.json"}) {
    const std::string a = ReadFile(base / "sim" / file);
    const std::string b = ReadFile(base / "dist" / file);
    EXPECT_FALSE(a.empty()) << file;
    EXPECT_TRUE(a == b) << file << " differs between the runners";
  }
  fs::remove_all(base);
}

TEST(RunnerEquivalenceTest, RecordedFilesAreTheSame2DSurveillance) {
  Scenario sc = Load("surveillance_fig16.yaml");
  sc.duration = std::min(sc.duration, 10.0);
  ExpectSameFiles(sc);
}

// The 3D plant's disturbance on [omega, tau, u] and the 3D robust term: each agent core
// draws its own delta as swarm-sim's does, so the rows agree bit for bit.
TEST(RunnerEquivalenceTest, ThreeDWithADisturbanceAndTheRobustTerm) {
  Scenario sc = Load("climbing_two_ring_robust.yaml");
  ASSERT_EQ(sc.model, AgentModel::k3D);
  ASSERT_FALSE(sc.disturbance.tau.Zero());
  ASSERT_TRUE(sc.controller_3d.robust.enabled);
  sc.duration = 3.0;
  sc.reshapes = {{1.5, TwoRingFormation(static_cast<int>(sc.AgentCount()), 12.0, 4.0, 0.3)}};
  ExpectSameRows(sc);
  ExpectSameFiles(sc);
}

TEST(RunnerEquivalenceTest, RecordedFilesAreTheSame2DReshape) {
  Scenario sc = Load("table3_transformation.yaml");
  sc.duration = 3.0;
  sc.reshapes[0].t = 1.0;
  sc.reshapes[1].t = 2.0;
  ExpectSameFiles(sc);
}

TEST(RunnerEquivalenceTest, RecordedFilesAreTheSame3D) {
  Scenario sc = Load("climbing_octahedron_short.yaml");
  ASSERT_EQ(sc.model, AgentModel::k3D);
  ExpectSameFiles(sc);
}

// The factory is the scenario's model, options, disturbance and sensor, nothing else.
TEST(AgentFactoryTest, MakesTheCoreTheScenarioDescribes) {
  const Scenario sc = Load("surveillance_fig16.yaml");
  const std::size_t n = sc.AgentCount();
  for (std::size_t i = 0; i < n; ++i) {
    const int id = static_cast<int>(i) + 1;
    AgentCore made = MakeAgentCore(sc, id);
    AgentCore by_hand =
        MakeAgentCore2D(id, sc.agents[i], sc.controller, sc.disturbance, sc.surveillance.sensor);
    EXPECT_EQ(made.id(), id);
    EXPECT_EQ(made.model(), AgentModel::k2D);
    const SlotAssignment slot = AssignSlot(0, sc.formation.name, sc.formation.slots[i]);
    made.OfferSlot(slot);
    by_hand.OfferSlot(slot);
    VirtualStructure vs(sc.leader, sc.leader_initial);
    for (long k = 0; k < 200; ++k) {
      const VirtualLeaders3D l = Leaders3DFromSnapshot(vs.Snapshot());
      const double t = static_cast<double>(k) * sc.dt;
      ASSERT_TRUE(SameReport(made.Step(0, l, t, sc.dt), by_hand.Step(0, l, t, sc.dt)));
      vs.Step(sc.dt);
    }
  }
  EXPECT_THROW(MakeAgentCore(sc, 0), std::invalid_argument);
  EXPECT_THROW(MakeAgentCore(sc, static_cast<int>(n) + 1), std::invalid_argument);
  const Scenario three = Load("climbing_two_ring.yaml");
  EXPECT_EQ(MakeAgentCore(three, 1).model(), AgentModel::k3D);
  // 3D: the scenario's disturbance reaches the plant (the core made without it drifts off).
  const Scenario disturbed = Load("climbing_two_ring_robust.yaml");
  ASSERT_FALSE(disturbed.disturbance.Zero());
  for (std::size_t i = 0; i < disturbed.AgentCount(); ++i) {
    const int id = static_cast<int>(i) + 1;
    AgentCore made = MakeAgentCore(disturbed, id);
    AgentCore by_hand =
        MakeAgentCore3D(id, disturbed.agents_3d[i], disturbed.controller_3d, disturbed.disturbance);
    AgentCore undisturbed = MakeAgentCore3D(id, disturbed.agents_3d[i], disturbed.controller_3d);
    const SlotAssignment slot =
        AssignSlot(0, disturbed.formation.name, disturbed.formation.slots[i]);
    for (AgentCore* core : {&made, &by_hand, &undisturbed}) core->OfferSlot(slot);
    VirtualStructure vs(disturbed.leader, disturbed.leader_initial);
    AgentTickReport last, last_undisturbed;
    for (long k = 0; k < 100; ++k) {
      const VirtualLeaders3D l = Leaders3DFromSnapshot(vs.Snapshot());
      const double t = static_cast<double>(k) * disturbed.dt;
      last = made.Step(0, l, t, disturbed.dt);
      ASSERT_TRUE(SameReport(last, by_hand.Step(0, l, t, disturbed.dt)));
      last_undisturbed = undisturbed.Step(0, l, t, disturbed.dt);
      vs.Step(disturbed.dt);
    }
    EXPECT_FALSE(SameReport(last, last_undisturbed)) << "agent " << id;
  }
  Scenario mixed = three;
  mixed.agents.push_back({});
  EXPECT_THROW(MakeAgentCore(mixed, 1), std::invalid_argument);
}

}  // namespace
}  // namespace swarm
