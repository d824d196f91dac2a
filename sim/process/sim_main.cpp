// swarm-sim: runs a whole scenario in one process and writes agents.csv, leaders.csv,
// summary.json and the plots to --out.

#include <CLI/CLI.hpp>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <iostream>
#include <nlohmann/json.hpp>
#include <optional>

#include "config/scenario/scenario_loader.h"
#include "sim/record/run_recorder.h"
#include "sim/runner/simulation.h"

namespace {

int Run(int argc, char** argv) {
  CLI::App app{"swarm-sim: run a formation scenario in one process"};
  std::string scenario_path;
  std::string out_dir;
  bool no_plots = false;
  bool quiet = false;
  app.add_option("scenario", scenario_path, "scenario YAML file")->required();
  auto* out_option = app.add_option("--out", out_dir, "output folder");
  app.add_flag("--no-plots", no_plots, "do not write the PNG plots");
  app.add_flag("-q,--quiet", quiet, "no summary on stdout");
  bool describe = false;
  std::optional<int> agent_count;
  app.add_flag("--describe", describe,
               "validate the scenario and print what a run of it needs as JSON (agent count, "
               "roles), without running it")
      ->excludes(out_option);
  app.add_option("-n", agent_count, "agent count override (as the process shells take it)")
      ->check(CLI::Range(1, 1000000));
  CLI11_PARSE(app, argc, argv);
  if (!describe && out_dir.empty()) {
    std::cerr << "swarm-sim: --out is required (or --describe)\n";
    return 2;
  }

  swarm::Scenario scenario;
  try {
    scenario = swarm::LoadScenarioFile(scenario_path, agent_count);
  } catch (const swarm::ConfigError& e) {
    std::cerr << e.what() << '\n' << "swarm-sim: invalid scenario, nothing written\n";
    return 2;
  }
  if (describe) {
    // The launcher's one source of truth about a scenario (scripts/swarm up).
    nlohmann::json j = {{"name", scenario.name},
                        {"agents", scenario.AgentCount()},
                        {"dt", scenario.dt},
                        {"duration", scenario.duration},
                        {"model", swarm::AgentModelName(scenario.model)},
                        {"target", scenario.surveillance.enabled}};
    if (scenario.surveillance.enabled) {
      const swarm::SurveillanceSetup& sv = scenario.surveillance;
      j["surveillance"] = {{"case", swarm::SurveillanceCaseName(sv.planned_case)},
                           {"n_star", sv.n_star},
                           {"count_from_plan", sv.count_from_plan}};
    }
    std::cout << j.dump() << '\n';
    return 0;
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
