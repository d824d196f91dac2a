// In-process throughput of the control law and the plant: agent-steps per second for
// N agents on one thread (control-law evaluation + RK4 step per agent per tick), the
// same through swarm-sim's runner (Simulation::Tick: the agents' cores, 2D and 3D), and
// the cost of one control-law evaluation.
//
//   build/sim/swarm-bench-sim                      # all
//   build/sim/swarm-bench-sim --benchmark_filter=Tick
//
// The "items_per_second" counter of BM_SwarmTick and BM_SimulationTick* is agent-steps/s.
//
// BM_TableOneAccuracy/<dt in ms>/<law> is no timing: it runs config/table1_hexagon.yaml
// once at dt = 1, 10 or 50 ms with law hold (0) or continuous (1) and reports the max
// pos_err over the agents at t = 20, 40, 60 s as counters (docs/math.md section 8.6):
//
//   build/sim/swarm-bench-sim --benchmark_filter=TableOneAccuracy

#include <benchmark/benchmark.h>

#include <algorithm>
#include <random>
#include <string>
#include <vector>

#include "agent/control/formation_controller.h"
#include "agent/control/geometry.h"
#include "agent/control/unicycle.h"
#include "config/scenario/scenario.h"
#include "config/scenario/scenario_loader.h"
#include "coordinator/plan/formation.h"
#include "leader/structure/virtual_structure.h"
#include "sim/runner/simulation.h"

namespace swarm {
namespace {

VirtualStructure Leaders() {
  return VirtualStructure(ChapterTwoLeaderParams(), ChapterTwoLeaderStart());
}

// N agents on a polygon of slots, started at random poses around it.
struct Swarm {
  FormationController2D law{ControllerOptions{}};
  std::vector<UnicycleState> states;
  std::vector<ControllerState> controllers;
};

Swarm MakeSwarm(std::size_t n) {
  std::mt19937_64 rng(42);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  Swarm s;
  s.states.reserve(n);
  s.controllers.reserve(n);
  const double radius = 10.0 + 0.01 * static_cast<double>(n);
  for (std::size_t i = 0; i < n; ++i) {
    const double alpha = kTwoPi * static_cast<double>(i) / static_cast<double>(n);
    s.controllers.push_back(FormationController2D::Start(Slot{radius, alpha}));
    s.states.push_back({-10 + radius * std::cos(alpha) + 20 * u(rng),
                        -20 + radius * std::sin(alpha) + 20 * u(rng), kPi * u(rng),
                        5 + 3 * u(rng)});
  }
  return s;
}

void BM_SwarmTick(benchmark::State& state) {
  const auto n = static_cast<std::size_t>(state.range(0));
  Swarm swarm = MakeSwarm(n);
  VirtualStructure vs = Leaders();
  const double dt = 0.01;
  for (auto _ : state) {
    const LeaderGeometry g = ComputeLeaderGeometry(vs.Snapshot().leaders);
    for (std::size_t i = 0; i < n; ++i) {
      const ControlOutput out =
          swarm.law.Compute(swarm.controllers[i], swarm.states[i], g, &swarm.controllers[i]);
      swarm.states[i] = StepUnicycleRk4(swarm.states[i], out.input, dt);
    }
    vs.Step(dt);
    benchmark::ClobberMemory();
  }
  state.SetItemsProcessed(static_cast<int64_t>(state.iterations()) * static_cast<int64_t>(n));
  state.counters["agents"] = static_cast<double>(n);
}
BENCHMARK(BM_SwarmTick)->Arg(6)->Arg(100)->Arg(10000)->Arg(1000000)->Unit(benchmark::kMicrosecond);

// A scenario of n agents that never ends, for Simulation::Tick: 2D agents on a polygon
// of slots started at random poses around it (as MakeSwarm), or 3D agents on two rings.
Scenario BenchScenario(std::size_t n, bool three_d) {
  std::mt19937_64 rng(42);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  Scenario sc;
  sc.name = "bench";
  sc.dt = 0.01;
  sc.duration = 1e9;
  sc.leader = ChapterTwoLeaderParams();
  sc.leader_initial = ChapterTwoLeaderStart();
  const double radius = 10.0 + 0.01 * static_cast<double>(n);
  if (three_d) {
    sc.model = AgentModel::k3D;
    sc.formation = TwoRingFormation(static_cast<int>(n), radius);
    for (std::size_t i = 0; i < n; ++i) {
      const double alpha = kTwoPi * static_cast<double>(i) / static_cast<double>(n);
      sc.agents_3d.push_back({-10 + radius * std::cos(alpha) + 20 * u(rng),
                              -20 + radius * std::sin(alpha) + 20 * u(rng), 5 * u(rng),
                              kPi * u(rng), 0.1 * u(rng), 5 + 3 * u(rng)});
    }
    return sc;
  }
  sc.formation = RegularPolygonFormation(static_cast<int>(n), radius);
  for (std::size_t i = 0; i < n; ++i) {
    const double alpha = kTwoPi * static_cast<double>(i) / static_cast<double>(n);
    sc.agents.push_back({-10 + radius * std::cos(alpha) + 20 * u(rng),
                         -20 + radius * std::sin(alpha) + 20 * u(rng), kPi * u(rng),
                         5 + 3 * u(rng)});
  }
  return sc;
}

void SimulationTick(benchmark::State& state, bool three_d, ControlLaw law = ControlLaw::kHold) {
  const auto n = static_cast<std::size_t>(state.range(0));
  Scenario sc = BenchScenario(n, three_d);
  sc.controller.law = law;
  Simulation sim(sc);
  for (auto _ : state) {
    sim.Tick();
    benchmark::ClobberMemory();
  }
  state.SetItemsProcessed(static_cast<int64_t>(state.iterations()) * static_cast<int64_t>(n));
  state.counters["agents"] = static_cast<double>(n);
}

void BM_SimulationTick(benchmark::State& state) { SimulationTick(state, false); }
BENCHMARK(BM_SimulationTick)->Arg(6)->Arg(100)->Arg(10000)->Unit(benchmark::kMicrosecond);

// The same with eq. 2.9 held (`law: continuous`), for the cost of the law designed for the
// hold (BM_SimulationTick, the default).
void BM_SimulationTickContinuousLaw(benchmark::State& state) {
  SimulationTick(state, false, ControlLaw::kContinuous);
}
BENCHMARK(BM_SimulationTickContinuousLaw)->Arg(10000)->Unit(benchmark::kMicrosecond);

// As swarm-sim runs it: every row goes to an observer (here one that sums pos_err).
void BM_SimulationTickObserved(benchmark::State& state) {
  const auto n = static_cast<std::size_t>(state.range(0));
  Simulation sim(BenchScenario(n, false));
  double sum = 0.0;
  Simulation::TickObserver observer;
  observer.on_agent = [&sum](const AgentSample& s) { sum += s.control.pos_err; };
  for (auto _ : state) {
    sim.Tick(observer);
    benchmark::ClobberMemory();
  }
  benchmark::DoNotOptimize(sum);
  state.SetItemsProcessed(static_cast<int64_t>(state.iterations()) * static_cast<int64_t>(n));
  state.counters["agents"] = static_cast<double>(n);
}
BENCHMARK(BM_SimulationTickObserved)->Arg(6)->Arg(100)->Arg(10000)->Unit(benchmark::kMicrosecond);

// The batch (sim/runner/agent_batch.h): the same scenario stepped through AgentBatch2D,
// /<N>/<threads>/<law: 0 hold, 1 continuous>. Side by side with BM_SimulationTick (the
// per-agent path) in one run: items_per_second is agent-steps/s, CPU time is the calling
// thread's only, so compare wall times ("Time") for two threads. "vector_share" is the
// fraction of agent-steps the vector kernel took (the rest: the per-agent law). No N = 1e6
// row: BenchScenario's ring grows with N (10 km at 1e6), and the frame's turn moves those
// slots at km/s, so most agents are outside the hold design's regime and the per-agent law
// steps them (vector_share 0.13): a measurement of that, not of the batch.
void BM_BatchTick(benchmark::State& state) {
  const auto n = static_cast<std::size_t>(state.range(0));
  Scenario sc = BenchScenario(n, false);
  sc.controller.law = state.range(2) == 0 ? ControlLaw::kHold : ControlLaw::kContinuous;
  Simulation sim(sc, RunnerOptions{true, static_cast<int>(state.range(1))});
  for (auto _ : state) {
    sim.Tick();
    benchmark::ClobberMemory();
  }
  state.SetItemsProcessed(static_cast<int64_t>(state.iterations()) * static_cast<int64_t>(n));
  state.counters["agents"] = static_cast<double>(n);
  state.counters["threads"] = static_cast<double>(state.range(1));
  const AgentBatch2D::LaneCounts lanes = sim.batch()->lane_counts();
  state.counters["vector_share"] =
      static_cast<double>(lanes.vector) / static_cast<double>(lanes.vector + lanes.per_agent);
}
BENCHMARK(BM_BatchTick)
    ->Args({6, 1, 0})
    ->Args({100, 1, 0})
    ->Args({10000, 1, 0})
    ->Args({10000, 2, 0})
    ->Args({10000, 1, 1})
    ->Args({10000, 2, 1})
    ->UseRealTime()
    ->Unit(benchmark::kMicrosecond);

void BM_SimulationTick3D(benchmark::State& state) { SimulationTick(state, true); }
BENCHMARK(BM_SimulationTick3D)->Arg(6)->Arg(100)->Arg(10000)->Unit(benchmark::kMicrosecond);

void BM_ControlLaw(benchmark::State& state) {
  Swarm swarm = MakeSwarm(1024);
  const LeaderGeometry g = ComputeLeaderGeometry(Leaders().Snapshot().leaders);
  std::size_t i = 0;
  for (auto _ : state) {
    benchmark::DoNotOptimize(
        swarm.law.Compute(swarm.controllers[i], swarm.states[i], g, &swarm.controllers[i]));
    i = (i + 1) & 1023;
  }
}
BENCHMARK(BM_ControlLaw);

void BM_Rk4Step(benchmark::State& state) {
  UnicycleState z{1, 2, 0.3, 4};
  for (auto _ : state) {
    z = StepUnicycleRk4(z, {0.1, 0.01}, 1e-3);
    benchmark::DoNotOptimize(z);
  }
}
BENCHMARK(BM_Rk4Step);

void BM_LeaderStep(benchmark::State& state) {
  VirtualStructure vs = Leaders();
  for (auto _ : state) {
    vs.Step(1e-3);
    benchmark::DoNotOptimize(vs.Snapshot());
  }
}
BENCHMARK(BM_LeaderStep);

// The Table I run at a given dt and law; counters: max pos_err (m) at t = 20, 40, 60 s.
void BM_TableOneAccuracy(benchmark::State& state) {
  Scenario sc = LoadScenarioFile(std::string(SWARM_SOURCE_DIR) + "/config/table1_hexagon.yaml");
  sc.dt = static_cast<double>(state.range(0)) * 1e-3;
  sc.controller.law = state.range(1) == 0 ? ControlLaw::kHold : ControlLaw::kContinuous;
  state.SetLabel(std::string(ControlLawName(sc.controller.law)));
  double at[3] = {0, 0, 0};
  for (auto _ : state) {
    Simulation sim(sc);
    const long ticks[3] = {sc.TickOf(20), sc.TickOf(40), sc.TickOf(60)};
    double* slot = nullptr;
    Simulation::TickObserver observer;
    observer.on_agent = [&slot](const AgentSample& s) {
      if (slot) *slot = std::max(*slot, s.control.pos_err);
    };
    while (!sim.done()) {
      slot = nullptr;
      for (int i = 0; i < 3; ++i) {
        if (sim.tick() == ticks[i]) slot = &at[i];
      }
      sim.Tick(observer);
    }
  }
  state.counters["pos_err_20s"] = at[0];
  state.counters["pos_err_40s"] = at[1];
  state.counters["pos_err_60s"] = at[2];
}
BENCHMARK(BM_TableOneAccuracy)
    ->ArgsProduct({{1, 10, 50}, {0, 1}})
    ->Iterations(1)
    ->Unit(benchmark::kMillisecond);

}  // namespace
}  // namespace swarm

BENCHMARK_MAIN();
