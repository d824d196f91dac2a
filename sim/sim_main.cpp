// swarm-sim: runs a whole scenario in one process and writes agents.csv, leaders.csv,
// summary.json and the plots to --out.

#include <CLI/CLI.hpp>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <iostream>

#include "sim/run_recorder.h"
#include "sim/scenario_loader.h"
#include "sim/simulation.h"

namespace {

int Run(int argc, char** argv) {
  CLI::App app{"swarm-sim: run a formation scenario in one process"};
  std::string scenario_path;
  std::string out_dir;
  bool no_plots = false;
  bool quiet = false;
  app.add_option("scenario", scenario_path, "scenario YAML file")->required();
  app.add_option("--out", out_dir, "output folder")->required();
  app.add_flag("--no-plots", no_plots, "do not write the PNG plots");
  app.add_flag("-q,--quiet", quiet, "no summary on stdout");
  CLI11_PARSE(app, argc, argv);

  swarm::Scenario scenario;
  try {
    scenario = swarm::LoadScenarioFile(scenario_path);
  } catch (const swarm::ConfigError& e) {
    std::cerr << e.what() << '\n' << "swarm-sim: invalid scenario, nothing written\n";
    return 2;
  }

  const auto start = std::chrono::steady_clock::now();
  swarm::Simulation sim(scenario);
  swarm::RunRecorder recorder(out_dir, scenario);
  recorder.BeginFormation(0.0, scenario.formation);
  while (!sim.done()) {
    const long tick = sim.tick();
    const double t = sim.time();
    swarm::Simulation::TickObserver observer;
    observer.on_formation = [&](const swarm::Formation& f) { recorder.BeginFormation(t, f); };
    observer.on_leaders = [&](const swarm::LeaderSnapshot& s) {
      recorder.RecordLeaders(tick, t, s);
    };
    observer.on_agent = [&](const swarm::AgentSample& s) { recorder.RecordAgent(tick, t, s); };
    observer.on_agent_3d = [&](const swarm::AgentSample3D& s) {
      recorder.RecordAgent3D(tick, t, s);
    };
    sim.Tick(observer);
  }
  const double wall =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  const swarm::RunSummary summary = recorder.Finish(wall);
  if (!quiet) std::cout << swarm::FormatRunSummary(summary, scenario.tolerance);
  if (!no_plots) {
    if (swarm::PlotRun(out_dir) != 0) {
      std::cerr << "swarm-sim: plotting failed (scripts/plot_run.py " << out_dir << ")\n";
      return 1;
    }
    if (!quiet)
      std::cout << "  plots: " << out_dir << "/trajectories.png, "
                << (scenario.model == swarm::AgentModel::k3D ? out_dir + "/side.png, " : "")
                << out_dir << "/errors.png\n";
  }
  if (!quiet) std::cout << "  output: " << out_dir << "/{agents.csv,leaders.csv,summary.json}\n";
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  try {
    return Run(argc, argv);
  } catch (const std::exception& e) {
    std::cerr << "swarm-sim: " << e.what() << '\n';
    return EXIT_FAILURE;
  }
}
