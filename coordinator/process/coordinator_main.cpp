// swarm-coordinator: the command line's wiring. `run` is the daemon (coordinator_daemon.h);
// reshape, guide, status and stop are its clients (cli_client.h); plan-surveillance is
// computed locally (plan_surveillance.h); dds-config prints a role's Cyclone config;
// view serves a finished run folder to the browser (view_server.h).

#include <pthread.h>

#include <CLI/CLI.hpp>
#include <csignal>
#include <cstdint>
#include <cstdio>
#include <filesystem>
#include <iostream>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

#include "coordinator/journal/coordinator_journal.h"
#include "coordinator/process/cli_client.h"
#include "coordinator/process/cli_requests.h"
#include "coordinator/process/coordinator_daemon.h"
#include "coordinator/process/plan_surveillance.h"
#include "coordinator/process/view_server.h"
#include "idl/command_line.h"
#include "idl/discovery.h"
#include "idl/shell.h"
#include "sim/record/recording_resume.h"

namespace swarm {
namespace {

// `view RUN_DIR`: serves the recording until SIGINT or SIGTERM. The signals are blocked
// before the server's threads start (they inherit the mask), so only sigwait takes them.
int ViewCommand(const std::string& run_dir, int port) {
  sigset_t signals;
  sigemptyset(&signals);
  sigaddset(&signals, SIGINT);
  sigaddset(&signals, SIGTERM);
  pthread_sigmask(SIG_BLOCK, &signals, nullptr);
  view::RunReplay replay = view::LoadRunReplay(run_dir);
  const std::size_t frames = replay.frames.size();
  view::ViewServer server(std::move(replay), port);
  std::printf("view: %s\n", server.Url().c_str());
  std::fprintf(stderr, "swarm-coordinator view: %zu frames of %s; Ctrl-C stops\n", frames,
               run_dir.c_str());
  std::fflush(stdout);
  int received = 0;
  sigwait(&signals, &received);
  return 0;
}

int Main(int argc, char** argv) {
  CLI::App app{"swarm-coordinator: formation coordinator daemon (run) and its command line"};
  app.require_subcommand(1);
  ClientOptions client;

  shell::RunOptions run_options;
  std::string run_dir;
  bool manual = false;
  CLI::App* run = app.add_subcommand("run", "the daemon: publish slots, watch agents, record");
  shell::AddRunOptions(*run, run_options);
  run->add_option("--run-dir", run_dir, "write agents.csv, leaders.csv, summary.json, plots here");
  run->add_flag("--manual-reshapes", manual,
                "do not carry out the scenario's reshapes (the CLI will)");
  std::string resume_dir;
  run->add_option("--resume", resume_dir,
                  "realtime only: take over the running run in DIR whose coordinator was lost: "
                  "its state from DIR/coordinator.journal and the live agents, the recording "
                  "continued in DIR (the gap marked); DIR is the run folder")
      ->type_name("DIR");
  std::optional<int> view_port;
  run->add_option("--view", view_port,
                  "serve the live view on 127.0.0.1:PORT (0: a free port; the URL goes to "
                  "stderr and RUN_DIR/view.url)")
      ->check(CLI::Range(0, 65535));

  auto add_client = [&](CLI::App* sub) {
    shell::AddDomainOption(*sub, client.domain, client.discovery);
    sub->add_option("--timeout", client.timeout_s, "s to wait for the coordinator")
        ->check(CLI::Range(0.1, 600.0));
  };
  std::string target;
  std::int64_t at_tick = -1;
  std::optional<double> spacing;
  CLI::App* reshape =
      app.add_subcommand("reshape", "change the formation (built-in name or YAML file)");
  reshape
      ->add_option("formation", target,
                   "hexagon, line, triangle, polygon, grid, wedge (3D runs: also octahedron, "
                   "two_ring), or a file")
      ->required();
  reshape->add_option("--spacing", spacing,
                      "a built-in shape's least distance between slots, m (default: the "
                      "shape's; coordinator/plan/formation.h)");
  reshape->add_option("--at-tick", at_tick, "lockstep: the leader tick the change lands on")
      ->check(CLI::NonNegativeNumber);
  std::optional<std::string> assign;
  reshape->add_option("--assign", assign,
                      "who takes which slot: fixed (agent i takes slot i) or min_travel (least "
                      "total squared travel from the current slots); default: the scenario's "
                      "assignment");
  add_client(reshape);
  double speed = 0.0, omega = 0.0;
  CLI::App* guide = app.add_subcommand("guide", "move the formation: speed and turn rate");
  guide->add_option("--speed", speed, "VS speed, m/s")->required();
  guide->add_option("--omega", omega, "VS turn rate, rad/s")->required();
  add_client(guide);
  bool json_out = false;
  CLI::App* status = app.add_subcommand("status", "the swarm's health table");
  status->add_flag("--json", json_out, "print JSON");
  add_client(status);
  CLI::App* stop = app.add_subcommand("stop", "end the run (the recording is written)");
  add_client(stop);
  int remove_id = 0;
  CLI::App* remove = app.add_subcommand(
      "remove",
      "take agent ID out of a realtime run's formation (re-planned for the others); "
      "scripts/swarm remove also stops its process");
  remove->add_option("id", remove_id, "agent id, 1..N")->required()->check(CLI::PositiveNumber);
  add_client(remove);
  PlanSurveillanceArgs plan_args;
  CLI::App* plan = app.add_subcommand(
      "plan-surveillance", "N*, slots and Theta' range for surveilling a moving target (ch. IV)");
  plan->add_option("--vmin", plan_args.v_min, "V_min, UAV speed floor, m/s (> 0)");
  plan->add_option("--vmax", plan_args.v_max, "V_max, UAV speed cap, m/s (> V_min)");
  plan->add_option("--gamma", plan_args.gamma,
                   "sensor opening angle, rad, in (0, 2 pi); a number or k*pi/m, e.g. pi/2");
  plan->add_option("--vt", plan_args.v_target, "target speed v_t, m/s (>= 0)");
  plan->add_option("--range", plan_args.range, "sensor range L_min:L_max, m (default 8:12)");
  plan->add_option("--radius", plan_args.radius, "circle radius d, m (default mid-range)");
  plan->add_option("--alpha1", plan_args.alpha_1,
                   "first slot angle, rad, e.g. pi/4 (default 0 in case I, pi/4 in case II)");
  plan->add_option("--scenario", plan_args.scenario,
                   "a surveillance scenario file: the inputs from it instead of the options "
                   "above, and the band flown with its target, controller, dt and duration");
  plan->add_option("--coverage-goal", plan_args.coverage_goal,
                   "band: the flown coverage to find an N for, in (0, 1] (default 0.99)");
  plan->add_flag("--json", plan_args.json, "print JSON");
  plan->add_flag("--verify", plan_args.verify,
                 "search the smallest N that covers every phase and print it beside N*");

  std::string view_dir;
  int replay_port = 0;
  CLI::App* view = app.add_subcommand(
      "view",
      "serve a finished run folder (agents.csv, leaders.csv, summary.json) to the "
      "browser, with play/pause");
  view->add_option("run_dir", view_dir, "the run folder")
      ->required()
      ->check(CLI::ExistingDirectory);
  view->add_option("--port", replay_port, "port on 127.0.0.1 (default 0: a free one)")
      ->check(CLI::Range(0, 65535));

  std::string config_role;
  std::optional<std::uint32_t> config_domain;
  std::optional<std::string> config_discovery;
  CLI::App* dds_config = app.add_subcommand(
      "dds-config",
      "print the Cyclone DDS configuration a process of ROLE uses (idl/discovery.h); exit 2 "
      "if the domain's ports would collide");
  dds_config->add_option("role", config_role, "coordinator, leader, target, agent or client")
      ->required()
      ->check(CLI::IsMember({"coordinator", "leader", "target", "agent", "client"}));
  shell::AddDomainOption(*dds_config, config_domain, config_discovery);

  // Misspelt commands and options are named with a suggestion before CLI11 parses (it
  // would say "A subcommand is required"); every usage error exits 2.
  std::vector<CommandOptions> commands;
  for (const CLI::App* sub : app.get_subcommands([](CLI::App*) { return true; })) {
    CommandOptions c{sub->get_name(), {}};
    for (const CLI::Option* opt : sub->get_options()) {
      for (const auto& n : opt->get_lnames()) c.options.push_back("--" + n);
      for (const auto& n : opt->get_snames()) c.options.push_back("-" + n);
    }
    commands.push_back(std::move(c));
  }
  if (auto why = CheckCommandWords(std::vector<std::string>(argv + 1, argv + argc), commands)) {
    std::fprintf(stderr, "swarm-coordinator: %s (see swarm-coordinator --help)\n", why->c_str());
    return 2;
  }
  if (auto exit_status = shell::ParseCommandLine(app, argc, argv)) return *exit_status;
  if (*plan) return PlanSurveillanceCommand(plan_args, std::cout, std::cerr);
  if (*dds_config) {
    const std::uint32_t domain = shell::ResolveDomain(config_domain);
    const dds::DiscoveryMode mode = shell::ResolveDiscovery(config_discovery);
    // Exactly what a process of the role hands to Cyclone ($SWARM_DDS_CONFIG_EXTRA too);
    // DdsConfigFor refuses a domain whose ports would collide (a usage error: exit 2).
    try {
      std::cout << shell::DdsConfigFor(dds::ParseProcessRole(config_role, "role"), domain, mode);
    } catch (const std::invalid_argument& e) {
      std::fprintf(stderr, "swarm-coordinator dds-config: %s\n", e.what());
      return 2;
    }
    return 0;
  }
  if (*run) {
    std::optional<CoordinatorJournal> journal;
    if (!resume_dir.empty()) {
      // A lockstep run is swarm-sim's tick for tick: its recording cannot have a gap.
      if (run_options.clock != "realtime") {
        std::fprintf(stderr,
                     "swarm-coordinator run: --resume: only a realtime run can be taken over "
                     "(--clock realtime); a lockstep run must equal swarm-sim's tick for tick\n");
        return 2;
      }
      std::error_code ec;
      if (!run_dir.empty() && !std::filesystem::equivalent(run_dir, resume_dir, ec)) {
        std::fprintf(stderr,
                     "swarm-coordinator run: --resume %s: the run folder is that one, not "
                     "--run-dir %s\n",
                     resume_dir.c_str(), run_dir.c_str());
        return 2;
      }
      run_dir = resume_dir;
    }
    try {
      if (!resume_dir.empty()) journal = ReadJournal(CoordinatorDaemon::JournalPath(run_dir));
      CoordinatorDaemon coordinator(run_options, run_dir, manual, view_port,
                                    journal ? &*journal : nullptr);
      return coordinator.Run();
    } catch (const JournalError& e) {
      std::fprintf(stderr, "swarm-coordinator run: --resume: %s\n", e.what());
      return 2;
    } catch (const RecordingReadError& e) {
      std::fprintf(stderr, "swarm-coordinator run: --resume: %s\n", e.what());
      return 2;
    }
  }
  client.runs_dir = RunsDir(SWARM_REPO_RUNS_DIR);
  if (*view) return ViewCommand(view_dir, replay_port);
  if (*reshape) return ReshapeCommandLine(client, target, at_tick, spacing, assign);
  if (*guide) return GuideCommandLine(client, speed, omega);
  if (*status) return StatusCommandLine(client, json_out);
  if (*remove) return RemoveCommandLine(client, remove_id);
  return StopCommandLine(client);
}

}  // namespace
}  // namespace swarm

int main(int argc, char** argv) {
  return swarm::shell::RunMain("swarm-coordinator", [&] { return swarm::Main(argc, argv); });
}
