#include "coordinator/process/status_table.h"

#include <cstdio>
#include <sstream>

namespace swarm {

nlohmann::json StatusJson(const StatusFacts& facts, const SwarmMonitor& monitor,
                          std::int64_t now_ns, bool with_agents) {
  nlohmann::json j;
  j["agent_count"] = facts.agent_count;
  j["model"] = AgentModelName(facts.model);
  j["alive"] = monitor.AliveCount(now_ns);
  if (facts.leader) {
    j["leader"] = {{"tick", facts.leader->tick},
                   {"t", facts.leader->t},
                   {"epoch", facts.leader->epoch},
                   {"formation", facts.leader->formation}};
  } else {
    j["leader"] = nullptr;
  }
  j["pending_reshape"] =
      facts.pending_reshape ? nlohmann::json(*facts.pending_reshape) : nlohmann::json(nullptr);
  j["bad_samples"] = facts.bad_samples;
  if (!with_agents) return j;
  j["agents"] = nlohmann::json::array();
  for (const auto& a : monitor.agents()) {
    nlohmann::json row = {{"id", a.id}, {"alive", monitor.Alive(a.id, now_ns)}};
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
    os << "leader: tick " << l["tick"].get<std::uint64_t>() << ", t = " << l["t"].get<double>()
       << " s, epoch " << l["epoch"].get<std::uint32_t>() << " ("
       << l["formation"].get<std::string>() << ")\n";
  }
  os << "agents alive: " << j["alive"].get<int>() << " of " << j["agent_count"].get<int>() << "\n";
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
                    a["alive"].get<bool>() ? "yes" : "no");
    } else {
      std::snprintf(line, sizeof line, "%5d  %-5s  %12.3e  %12.3e  %13.3e  %-14s  %llu\n",
                    a["id"].get<int>(), a["alive"].get<bool>() ? "yes" : "no",
                    a["pos_err"].get<double>(), a["e_l"].get<double>(), a["e_theta"].get<double>(),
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
