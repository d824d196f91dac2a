// swarm-sim: runs a whole scenario in one process and writes agents.csv, leaders.csv,
// summary.json and the plots to --out.

#include <unistd.h>

#include <CLI/CLI.hpp>
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <iostream>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>

#include "config/scenario/scenario_loader.h"
#include "idl/command_line.h"
#include "sim/record/run_recorder.h"
#include "sim/runner/simulation.h"

namespace {

// A progress line on stderr while the run goes, only when stderr is a terminal (logs and
// pipes stay clean): bar, run time, wall time and ETA, redrawn at most 4 times a second.
class ProgressLine {
 public:
  ProgressLine(bool enabled, double duration)
      : enabled_(enabled), duration_(duration), start_(std::chrono::steady_clock::now()) {}

  void Update(double t) {
    if (!enabled_) return;
    const auto now = std::chrono::steady_clock::now();
    if (drawn_ && now - last_ < std::chrono::milliseconds(250)) return;
    last_ = now;
    drawn_ = true;
    const double fraction = duration_ > 0.0 ? std::clamp(t / duration_, 0.0, 1.0) : 1.0;
    const double elapsed = std::chrono::duration<double>(now - start_).count();
    const double eta = fraction > 0.0 ? elapsed * (1.0 - fraction) / fraction : 0.0;
    constexpr int kWidth = 30;
    const int filled = static_cast<int>(fraction * kWidth);
    std::fprintf(stderr, "\rswarm-sim [%-*s] %3.0f%%  t %.1f/%.1f s  %.0f s, ETA %.0f s ", kWidth,
                 std::string(static_cast<std::size_t>(filled), '#').c_str(), 100.0 * fraction, t,
                 duration_, elapsed, eta);
    std::fflush(stderr);
  }
  /// Clears the line (before the summary is printed).
  void Done() {
    if (enabled_ && drawn_) std::fprintf(stderr, "\r\033[K");
  }

 private:
  bool enabled_;
  double duration_;
  std::chrono::steady_clock::time_point start_;
  std::chrono::steady_clock::time_point last_{};
  bool drawn_ = false;
};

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
  swarm::RunnerOptions runner;
  auto* batch_option =
      app.add_flag("--batch", runner.batch,
                   "step the agents laid out for the vector unit (2D runs; the same numbers as "
                   "the default per-agent path, faster for many agents: sim/runner/agent_batch.h)");
  app.add_option("--threads", runner.threads, "threads of --batch (default 1)")
      ->check(CLI::Range(1, 64))
      ->needs(batch_option);
  if (auto exit_status = swarm::shell::ParseCommandLine(app, argc, argv)) return *exit_status;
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
    j["faults"] = nlohmann::json::array();
    for (const swarm::FaultSpec& f : scenario.faults) {
      nlohmann::json fault = {{"t", f.t},
                              {"action", swarm::FaultActionName(f.action)},
                              {"target", swarm::FaultTargetName(f.target)}};
      if (f.target == swarm::FaultSpec::Target::kAgent) fault["agent"] = f.agent;
      if (f.action == swarm::FaultSpec::Action::kStop) fault["for"] = f.for_s;
      j["faults"].push_back(fault);
    }
    std::cout << j.dump() << '\n';
    return 0;
  }

  if (runner.batch) {
    if (const std::string why = swarm::AgentBatchRefusal(scenario); !why.empty()) {
      std::cerr << "swarm-sim: --batch: " << why << '\n';
      return 2;
    }
  }
  const auto start = std::chrono::steady_clock::now();
  swarm::Simulation sim(scenario, runner);
  swarm::RunRecorder recorder(out_dir, scenario);
  recorder.BeginFormation(0.0, scenario.formation);
  ProgressLine progress(!quiet && ::isatty(STDERR_FILENO) == 1, scenario.duration);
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
    progress.Update(sim.time());
  }
  progress.Done();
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
