// The cost of a reshape's slot assignment (coordinator/plan/slot_assignment.h): the least
// total squared travel for N agents, N = 100, 500, 1000, in milliseconds. Issue #12's
// budget: < 50 ms at N = 500 (the coordinator computes it once per reshape, before it
// publishes the slots).
//
//   build/coordinator/swarm-bench-assign
//   build/coordinator/swarm-bench-assign --benchmark_filter=Shapes
//
// BM_AssignShapes is a reshape of the built-ins (hexagon rings -> grid, both spaced as the
// defaults); BM_AssignRandom assigns N points uniform in a disc to N others, a harder case
// for the solver (no structure for the dual to find at once).

#include <benchmark/benchmark.h>

#include <cmath>
#include <random>
#include <vector>

#include "agent/control/geometry.h"
#include "coordinator/plan/formation.h"
#include "coordinator/plan/slot_assignment.h"

namespace swarm {
namespace {

std::vector<Eigen::Vector3d> DiscPoints(std::size_t n, double radius, std::uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  std::vector<Eigen::Vector3d> points;
  for (std::size_t i = 0; i < n; ++i) {
    const double r = radius * std::sqrt(unit(rng));
    const double a = kTwoPi * unit(rng);
    points.emplace_back(r * std::cos(a), r * std::sin(a), 0.0);
  }
  return points;
}

void Run(benchmark::State& state, const std::vector<Eigen::Vector3d>& from,
         const std::vector<Eigen::Vector3d>& to) {
  for (auto _ : state) {
    std::vector<int> a = MinSquaredTravelAssignment(from, to);
    benchmark::DoNotOptimize(a.data());
    benchmark::ClobberMemory();
  }
  state.counters["agents"] = static_cast<double>(from.size());
}

void BM_AssignShapes(benchmark::State& state) {
  const int n = static_cast<int>(state.range(0));
  Run(state, SlotPoints(HexagonFormation(n).slots), SlotPoints(GridFormation(n).slots));
}
BENCHMARK(BM_AssignShapes)->Arg(100)->Arg(500)->Arg(1000)->Unit(benchmark::kMillisecond);

void BM_AssignRandom(benchmark::State& state) {
  const auto n = static_cast<std::size_t>(state.range(0));
  // The disc of a hexagon of n slots at the default spacing: as spread as a real formation.
  const double radius = kHexagonSpacing * std::sqrt(static_cast<double>(n) / 3.0);
  Run(state, DiscPoints(n, radius, 1), DiscPoints(n, radius, 2));
}
BENCHMARK(BM_AssignRandom)->Arg(100)->Arg(500)->Arg(1000)->Unit(benchmark::kMillisecond);

}  // namespace
}  // namespace swarm

BENCHMARK_MAIN();
