#include "coordinator/process/cli_client.h"

#include <algorithm>
#include <cstdio>
#include <iostream>
#include <nlohmann/json.hpp>

#include "coordinator/process/cli_requests.h"
#include "coordinator/process/status_table.h"
#include "idl/dds.h"
#include "idl/requests.h"
#include "idl/shell.h"
#include "idl/wire.h"

namespace swarm {
namespace {

// A resend (same header) every 0.5 s until answered: a sample written while discovery
// completes can be lost, and the coordinator carries a request out once.
constexpr std::chrono::milliseconds kResend{500};

// One command's conversation with the coordinator, within one deadline.
class CoordinatorSession {
 public:
  CoordinatorSession(const ClientOptions& o, const char* verb)
      : options_(o),
        verb_(verb),
        deadline_(shell::MonotonicNs() + static_cast<std::int64_t>(o.timeout_s * 1e9)),
        domain_(shell::OpenDomain(dds::ProcessRole::kClient, o.domain, o.discovery)),
        participant_(domain_.Id()),
        client_(participant_, kResend),
        waitset_(participant_) {
    waitset_.Attach(client_.ack_reader());
  }

  /// Waits until the coordinator reads `outbox` and answers on the ack topic; false (and
  /// says so) when it does not within the deadline.
  template <class Request>
  bool Connect(dds::RequestOutbox<Request>& outbox) {
    if (outbox.writer().WaitForReaders(1, Remaining()) &&
        client_.ack_reader().WaitForWriters(1, Remaining())) {
      return true;
    }
    std::fprintf(stderr,
                 "swarm-coordinator %s: no coordinator answered within %.1f s (domain %u); is "
                 "the swarm up?\n",
                 verb_, options_.timeout_s, participant_.DomainId());
    return false;
  }

  /// Sends `request` and waits for its answer; nullopt (and says so) at the deadline.
  template <class Request>
  std::optional<CommandAnswer> Ask(dds::RequestOutbox<Request>& outbox, const Request& request) {
    const std::uint64_t id = client_.Send(outbox, request);
    std::optional<CommandAnswer> answer;
    while (!answer && shell::MonotonicNs() < deadline_) {
      waitset_.Wait(std::clamp<std::int64_t>(Remaining(), 0, DDS_MSECS(100)));
      client_.TakeAnswers([&](std::uint64_t request_id, const CommandAnswer& a) {
        if (request_id == id) answer = a;
      });
      client_.ResendDue();
    }
    if (!answer) {
      // The outbox and the request may go once this returns: never resend them.
      client_.Forget(id);
      // A dead coordinator from a busy one: its ack writer's 1 s liveliness lease lapses
      // once its process is gone (or stopped), while its discovery lingers for long.
      if (client_.ack_reader().LivelinessChanged().alive_count == 0) {
        std::fprintf(stderr,
                     "swarm-coordinator %s: no acknowledgement within %.1f s: the coordinator "
                     "is not alive (its writers' 1 s liveliness has lapsed: killed or "
                     "stopped)\n",
                     verb_, options_.timeout_s);
      } else {
        std::fprintf(stderr,
                     "swarm-coordinator %s: no acknowledgement within %.1f s, though the "
                     "coordinator is alive: it is busy (a longer --timeout may do)\n",
                     verb_, options_.timeout_s);
      }
    }
    return answer;
  }

  /// The run's facts (agent count, model, the leader's tick), from a status request
  /// without the agent table.
  std::optional<RunFacts> AskRunFacts() {
    dds::RequestOutbox<swarm_StatusRequest> outbox(participant_);
    if (!Connect(outbox)) return std::nullopt;
    swarm_StatusRequest request{};
    request.agents = false;
    const std::optional<CommandAnswer> answer = Ask(outbox, request);
    if (!answer) return std::nullopt;
    if (!answer->accepted) {
      std::fprintf(stderr, "swarm-coordinator %s: status refused: %s\n", verb_,
                   answer->reason.c_str());
      return std::nullopt;
    }
    std::optional<RunFacts> facts =
        RunFactsFromStatus(nlohmann::json::parse(answer->payload, nullptr, false));
    if (!facts) std::fprintf(stderr, "swarm-coordinator %s: malformed status answer\n", verb_);
    return facts;
  }

  const dds::Participant& participant() const { return participant_; }

 private:
  std::int64_t Remaining() const {
    return std::max<std::int64_t>(deadline_ - shell::MonotonicNs(), 0);
  }

  ClientOptions options_;
  const char* verb_;
  std::int64_t deadline_;
  dds::Domain domain_;
  dds::Participant participant_;
  dds::RequestClient client_;
  dds::WaitSet waitset_;
};

// The options with the run's domain and discovery mode (LocateRun), or nullopt after
// saying that no run was found (exit 2: nothing to wait for).
std::optional<ClientOptions> Located(const ClientOptions& o, const char* verb) {
  std::string why;
  const std::optional<ClientTarget> target = LocateRun(o.domain, o.discovery, o.runs_dir, &why);
  if (!target) {
    std::fprintf(stderr, "swarm-coordinator %s: %s\n", verb, why.c_str());
    return std::nullopt;
  }
  ClientOptions located = o;
  located.domain = target->domain;
  located.discovery = target->discovery;
  return located;
}

// Prints the outcome of a request; returns the exit status.
int Report(const char* verb, const std::optional<CommandAnswer>& answer) {
  if (!answer) return 3;
  if (!answer->accepted) {
    std::fprintf(stderr, "swarm-coordinator %s: refused: %s\n", verb, answer->reason.c_str());
    return 1;
  }
  std::cout << verb << ": accepted" << (answer->payload.empty() ? "" : " (" + answer->payload + ")")
            << "\n";
  return 0;
}

// Sends one request the coordinator acts on and prints the outcome.
template <class Request>
int Command(const ClientOptions& options, const char* verb, const Request& request) {
  const std::optional<ClientOptions> o = Located(options, verb);
  if (!o) return 2;
  CoordinatorSession session(*o, verb);
  dds::RequestOutbox<Request> outbox(session.participant());
  if (!session.Connect(outbox)) return 3;
  return Report(verb, session.Ask(outbox, request));
}

}  // namespace

int ReshapeCommandLine(const ClientOptions& options, const std::string& target,
                       std::int64_t at_tick, std::optional<double> spacing,
                       const std::optional<std::string>& assign) {
  constexpr const char* kVerb = "reshape";
  // What needs no run first: a path to nothing, an unknown name, a bad spacing or
  // assignment is refused before the run is looked for.
  if (auto why = CheckReshapeArguments(target, spacing)) {
    std::fprintf(stderr, "swarm-coordinator %s: %s\n", kVerb, why->c_str());
    return 2;
  }
  std::optional<AssignmentPolicy> assignment;  // nullopt: the scenario's
  if (assign) {
    std::string why;
    assignment = ParseAssignOption(*assign, &why);
    if (!assignment) {
      std::fprintf(stderr, "swarm-coordinator %s: %s\n", kVerb, why.c_str());
      return 2;
    }
  }
  const std::optional<ClientOptions> o = Located(options, kVerb);
  if (!o) return 2;
  CoordinatorSession session(*o, kVerb);
  dds::RequestOutbox<swarm_ReshapeRequest> outbox(session.participant());
  const std::optional<RunFacts> run = session.AskRunFacts();
  if (!run) return 3;
  ReshapeResolution resolved = ResolveReshape(target, at_tick, *run, spacing);
  if (!resolved.formation) {
    for (const auto& e : resolved.errors) {
      std::fprintf(stderr, "swarm-coordinator %s: %s\n", kVerb, e.c_str());
    }
    return 2;
  }
  const wire::ReshapeWire request(
      wire::ReshapeCommand{std::move(*resolved.formation), at_tick, assignment});
  if (!session.Connect(outbox)) return 3;
  // `request` lives until the answer: the sample points into its slots.
  return Report(kVerb, session.Ask(outbox, request.sample));
}

int GuideCommandLine(const ClientOptions& o, double speed, double omega) {
  if (auto why = wire::ValidateGuide(speed, omega)) {
    std::fprintf(stderr, "swarm-coordinator %s\n", why->c_str());
    return 2;
  }
  swarm_GuideRequest request{};
  request.speed = speed;
  request.omega = omega;
  return Command(o, "guide", request);
}

int StatusCommandLine(const ClientOptions& options, bool json) {
  const std::optional<ClientOptions> o = Located(options, "status");
  if (!o) return 2;
  CoordinatorSession session(*o, "status");
  dds::RequestOutbox<swarm_StatusRequest> outbox(session.participant());
  if (!session.Connect(outbox)) return 3;
  swarm_StatusRequest request{};
  request.agents = true;
  const std::optional<CommandAnswer> answer = session.Ask(outbox, request);
  if (!answer) return 3;
  if (!answer->accepted) return Report("status", answer);
  const auto j = nlohmann::json::parse(answer->payload, nullptr, false);
  if (j.is_discarded()) {
    std::fprintf(stderr, "swarm-coordinator status: malformed answer\n");
    return 1;
  }
  std::cout << (json ? j.dump(2) + "\n" : FormatStatus(j));
  return 0;
}

int StopCommandLine(const ClientOptions& o) { return Command(o, "stop", swarm_StopRequest{}); }

int RemoveCommandLine(const ClientOptions& options, int id) {
  constexpr const char* kVerb = "remove";
  const std::optional<ClientOptions> o = Located(options, kVerb);
  if (!o) return 2;
  CoordinatorSession session(*o, kVerb);
  dds::RequestOutbox<swarm_RemoveRequest> outbox(session.participant());
  const std::optional<RunFacts> run = session.AskRunFacts();
  if (!run) return 3;
  if (id < 1 || id > run->agent_count) {
    std::fprintf(stderr, "swarm-coordinator %s: agent %d: the run has agents 1..%d\n", kVerb, id,
                 run->agent_count);
    return 2;
  }
  if (!session.Connect(outbox)) return 3;
  swarm_RemoveRequest request{};
  request.agent = static_cast<std::uint32_t>(id);
  return Report(kVerb, session.Ask(outbox, request));
}

}  // namespace swarm
