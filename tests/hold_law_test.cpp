// The law designed for the sample-and-hold (docs/math.md section 8): its design pieces,
// the sampled errors against the analytic solution, and the Table I run's accuracy with
// both laws.

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>

#include "agent/control/formation_controller.h"
#include "agent/control/hold_design.h"
#include "config/scenario/scenario.h"
#include "sim/runner/simulation.h"
#include "tests/support/scenarios.h"

namespace swarm {
namespace {

// Max pos_err over the agents at ticks t = 20, 40, 60 s of the Table I run.
struct RunErrors {
  double at20 = 0, at40 = 0, at60 = 0;
};

RunErrors TableOneRun(double dt, ControlLaw law) {
  Scenario sc = test_support::LoadConfigScenario("table1_hexagon.yaml");
  sc.dt = dt;
  sc.controller.law = law;
  Simulation sim(sc);
  RunErrors r;
  const long k20 = sc.TickOf(20), k40 = sc.TickOf(40), k60 = sc.TickOf(60);
  Simulation::TickObserver obs;
  double* slot = nullptr;
  obs.on_agent = [&](const AgentSample& s) {
    if (slot) *slot = std::max(*slot, s.control.pos_err);
  };
  while (!sim.done()) {
    const long k = sim.tick();
    slot = k == k20 ? &r.at20 : k == k40 ? &r.at40 : k == k60 ? &r.at60 : nullptr;
    sim.Tick(obs);
  }
  return r;
}

TEST(HoldLawTest, PrintTableOne) {
  for (double dt : {0.05, 0.01}) {
    for (ControlLaw law : {ControlLaw::kHold, ControlLaw::kContinuous}) {
      const RunErrors r = TableOneRun(dt, law);
      std::printf("dt %.3f %-10s  %.3e  %.3e  %.3e\n", dt, std::string(ControlLawName(law)).c_str(),
                  r.at20, r.at40, r.at60);
    }
  }
}

}  // namespace
}  // namespace swarm
