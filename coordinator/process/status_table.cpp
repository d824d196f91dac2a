#include "coordinator/process/status_table.h"

#include <cstdio>
#include <sstream>

namespace swarm {
namespace {
// The alive column: yes / no, and why an agent is out of the formation.
std::string AliveText(const nlohmann::json& row) {
  const std::string member =
      row.contains("member") ? row["member"].get<std::string>() : std::string("member");
  const std::string alive = row["alive"].get<bool>() ? "yes" : "no";
  return member == "member" ? alive : alive + " (" + member + ")";
}
}  // namespace

nlohmann::json StatusJson(const StatusFacts& facts, const SwarmMonitor& monitor,
                          std::int64_t now_ns, bool with_agents) {
  nlohmann::json j;
  j["agent_count"] = facts.agent_count;
  j["model"] = AgentModelName(facts.model);
  j["alive"] = monitor.AliveCount(now_ns);
  auto state = [&](int id) {
    const auto i = static_cast<std::size_t>(id - 1);
    return i < facts.members.size() ? facts.members[i] : MemberState::kMember;
  };
  int members = 0;
  j["lost"] = nlohmann::json::array();
  j["leaving"] = nlohmann::json::array();
  for (int id = 1; id <= facts.agent_count; ++id) {
    const MemberState s = state(id);
    members += s == MemberState::kMember ? 1 : 0;
    if (s == MemberState::kLost) j["lost"].push_back(id);
    if (s == MemberState::kLeaving) j["leaving"].push_back(id);
  }
  j["members"] = members;
  if (facts.n_star) {
    j["surveillance"] = {{"n_star", *facts.n_star}, {"covered", members >= *facts.n_star}};
  }
  if (facts.leader) {
    j["leader"] = {{"tick", facts.leader->tick},   {"t", facts.leader->t},
                   {"epoch", facts.leader->epoch}, {"formation", facts.leader->formation},
                   {"lost", facts.leader->lost},   {"silent_s", facts.leader->silent_s}};
  } else {
    j["leader"] = nullptr;
  }
  j["pending_reshape"] =
      facts.pending_reshape ? nlohmann::json(*facts.pending_reshape) : nlohmann::json(nullptr);
  j["bad_samples"] = facts.bad_samples;
  if (!with_agents) return j;
  j["agents"] = nlohmann::json::array();
  for (const auto& a : monitor.agents()) {
    nlohmann::json row = {{"id", a.id},
                          {"alive", monitor.Alive(a.id, now_ns)},
                          {"member", MemberStateName(state(a.id))}};
    if (a.seen) {
      row["last_seen_s"] = static_cast<double>(now_ns - a.last_seen_ns) * 1e-9;
      row["tick"] = a.tick;
      row["epoch"] = a.epoch;
      row["pos_err"] = a.pos_err;
      row["e_l"] = a.e_l;
      row["e_theta"] = a.e_theta;
      row["mode"] = a.ModeName();
      row["participants"] = a.participants;
    }
    j["agents"].push_back(row);
  }
  return j;
}

std::string FormatStatus(const nlohmann::json& j) {
  std::ostringstream os;
  if (j["leader"].is_null()) {
    os << "leader: not heard yet\n";
  } else {
    const auto& l = j["leader"];
    const bool lost = l.contains("lost") && l["lost"].get<bool>();
    if (lost) {
      os << "leader: LOST, silent for " << l["silent_s"].get<double>() << " s (last: ";
    } else {
      os << "leader: ";
    }
    os << "tick " << l["tick"].get<std::uint64_t>() << ", t = " << l["t"].get<double>()
       << " s, epoch " << l["epoch"].get<std::uint32_t>() << " ("
       << l["formation"].get<std::string>() << ")" << (lost ? ")" : "") << "\n";
  }
  os << "agents alive: " << j["alive"].get<int>() << " of " << j["agent_count"].get<int>();
  if (j.contains("members") && j["members"].get<int>() != j["agent_count"].get<int>()) {
    os << "; in the formation: " << j["members"].get<int>();
    for (const char* key : {"lost", "leaving"}) {
      if (!j.contains(key) || j[key].empty()) continue;
      os << "; " << key << ":";
      for (const auto& id : j[key]) os << " " << id.get<int>();
    }
  }
  os << "\n";
  if (j.contains("surveillance")) {
    const auto& sv = j["surveillance"];
    os << "surveillance: " << j["members"].get<int>()
       << " UAVs on the circle, N* = " << sv["n_star"].get<int>()
       << (sv["covered"].get<bool>() ? ": covered\n" : ": NOT covered (fewer than N*)\n");
  }
  // 3D agents report |E_xy| and E_z in the e_l / e_theta columns (docs/processes.md).
  if (j.contains("model") && j["model"] == "3d") {
    os << "   id  alive  pos_err [m]   |E_xy| [m]    E_z [m]        mode        tick\n";
  } else {
    os << "   id  alive  pos_err [m]   e_l [m^2]     e_theta [rad]  mode        tick\n";
  }
  if (!j.contains("agents")) return os.str();
  char line[200];
  for (const auto& a : j["agents"]) {
    if (!a.contains("pos_err")) {
      std::snprintf(line, sizeof line, "%5d  %-5s  never seen\n", a["id"].get<int>(),
                    AliveText(a).c_str());
    } else {
      std::snprintf(line, sizeof line, "%5d  %-5s  %12.3e  %12.3e  %13.3e  %-14s  %llu\n",
                    a["id"].get<int>(), AliveText(a).c_str(), a["pos_err"].get<double>(),
                    a["e_l"].get<double>(), a["e_theta"].get<double>(),
                    a["mode"].get<std::string>().c_str(),
                    static_cast<unsigned long long>(a["tick"].get<std::uint64_t>()));
    }
    os << line;
  }
  return os.str();
}

std::optional<RunFacts> RunFactsFromStatus(const nlohmann::json& j) {
  if (!j.is_object() || !j.contains("agent_count") || !j["agent_count"].is_number_integer() ||
      !j.contains("model") || !j["model"].is_string()) {
    return std::nullopt;
  }
  RunFacts facts;
  facts.agent_count = j["agent_count"].get<int>();
  const std::string model = j["model"].get<std::string>();
  if (model == AgentModelName(AgentModel::k3D)) {
    facts.model = AgentModel::k3D;
  } else if (model == AgentModelName(AgentModel::k2D)) {
    facts.model = AgentModel::k2D;
  } else {
    return std::nullopt;
  }
  if (j.contains("leader") && j["leader"].is_object() && j["leader"].contains("tick")) {
    const auto& tick = j["leader"]["tick"];
    if (!tick.is_number_unsigned()) return std::nullopt;  // malformed, not a crash
    facts.leader_tick = tick.get<std::uint64_t>();
  }
  return facts;
}

}  // namespace swarm
