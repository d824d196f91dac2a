#include "coordinator/view/view_json.h"

#include <cmath>
#include <cstdio>
#include <string_view>

namespace swarm::view {
namespace {

// A number with at most `decimals` decimals, trailing zeros dropped; null if not finite.
void AppendFixed(std::string& out, double value, int decimals) {
  if (!std::isfinite(value)) {
    out += "null";
    return;
  }
  char buf[64];
  int n = std::snprintf(buf, sizeof buf, "%.*f", decimals, value);
  if (n <= 0 || n >= static_cast<int>(sizeof buf)) {
    // Beyond 1e50 m the page draws nothing sensible anyway; keep the JSON valid.
    n = std::snprintf(buf, sizeof buf, "%.17g", value);
    out.append(buf, static_cast<std::size_t>(n));
    return;
  }
  std::string_view s(buf, static_cast<std::size_t>(n));
  if (s.find('.') != std::string_view::npos) {
    while (s.back() == '0') s.remove_suffix(1);
    if (s.back() == '.') s.remove_suffix(1);
  }
  if (s == "-0") s = "0";
  out.append(s);
}

// `digits` significant digits (errors span many decades); null if not finite.
void AppendShort(std::string& out, double value, int digits) {
  if (!std::isfinite(value)) {
    out += "null";
    return;
  }
  char buf[32];
  const int n = std::snprintf(buf, sizeof buf, "%.*g", digits, value);
  out.append(buf, static_cast<std::size_t>(n));
}

// Full precision: run time and dt, which the page compares to the recording.
void AppendExact(std::string& out, double value) {
  if (!std::isfinite(value)) {
    out += "null";
    return;
  }
  char buf[32];
  const int n = std::snprintf(buf, sizeof buf, "%.17g", value);
  out.append(buf, static_cast<std::size_t>(n));
}

void AppendHistory(std::string& out, const std::vector<HistoryRow>& rows) {
  out += '[';
  for (std::size_t r = 0; r < rows.size(); ++r) {
    if (r) out += ',';
    out += '[';
    out += std::to_string(rows[r].index);
    out += ',';
    AppendExact(out, rows[r].t);
    const std::vector<float>& v = rows[r].values;
    for (std::size_t k = 0; k + 2 < v.size(); k += 3) {
      out += ',';
      AppendFixed(out, v[k], 3);
      out += ',';
      AppendFixed(out, v[k + 1], 3);
      out += ',';
      AppendShort(out, v[k + 2], 3);
    }
    out += ']';
  }
  out += ']';
}

void AppendSlots(std::string& out, const std::vector<Slot>& slots) {
  out += '[';
  for (std::size_t i = 0; i < slots.size(); ++i) {
    if (i) out += ',';
    out += '[';
    AppendFixed(out, slots[i].d, 7);
    out += ',';
    AppendFixed(out, slots[i].alpha, 7);
    out += ']';
  }
  out += ']';
}

}  // namespace

std::string JsonString(const std::string& text) {
  std::string out = "\"";
  for (const char c : text) {
    const auto u = static_cast<unsigned char>(c);
    if (c == '"' || c == '\\') {
      out += '\\';
      out += c;
    } else if (u < 0x20) {
      char buf[8];
      std::snprintf(buf, sizeof buf, "\\u%04x", u);
      out += buf;
    } else {
      out += c;
    }
  }
  out += '"';
  return out;
}

std::string EncodeInit(const ViewSetup& setup, const std::vector<HistoryRow>& history,
                       const std::optional<ReplayRange>& replay, const FormationOf& formation) {
  std::string out = "{\"mode\":";
  out += replay ? "\"replay\"" : "\"live\"";
  out += ",\"scenario\":" + JsonString(setup.scenario);
  out += ",\"model\":";
  out += setup.model == AgentModel::k3D ? "\"3d\"" : "\"2d\"";
  out += ",\"n\":" + std::to_string(setup.agent_count);
  out += ",\"dt\":";
  AppendExact(out, setup.dt);
  out += ",\"duration\":";
  AppendExact(out, setup.duration);
  out += ",\"lockstep\":";
  out += setup.lockstep ? "true" : "false";
  out += ",\"sensor\":";
  if (setup.sensor) {
    out += "{\"gamma\":";
    AppendExact(out, setup.sensor->gamma);
    out += ",\"l_min\":";
    AppendExact(out, setup.sensor->l_min);
    out += ",\"l_max\":";
    AppendExact(out, setup.sensor->l_max);
    out += ",\"mount\":";
    AppendExact(out, setup.sensor->mount_angle);
    out += '}';
  } else {
    out += "null";
  }
  out += ",\"history_period\":";
  AppendExact(out, setup.history_period);
  out += ",\"hist\":";
  AppendHistory(out, history);
  out += ",\"epoch\":" + std::to_string(formation.epoch);
  out += ",\"slots\":";
  AppendSlots(out, formation.slots);
  if (replay) {
    out += ",\"frames\":" + std::to_string(replay->frames);
    out += ",\"t_first\":";
    AppendExact(out, replay->t_first);
    out += ",\"t_last\":";
    AppendExact(out, replay->t_last);
  }
  out += '}';
  return out;
}

std::string EncodeFrame(const ViewFrame& f, const std::vector<HistoryRow>& history,
                        bool with_slots) {
  std::string out;
  out.reserve(64 + f.agents.size() * 48 + f.slots.size() * 20);
  out += "{\"tick\":" + std::to_string(f.tick);
  out += ",\"t\":";
  AppendExact(out, f.t);
  out += ",\"wall\":";
  AppendFixed(out, f.wall_s, 3);
  out += ",\"epoch\":" + std::to_string(f.epoch);
  out += ",\"formation\":" + JsonString(f.formation);
  if (with_slots) {
    out += ",\"slots\":";
    AppendSlots(out, f.slots);
  }
  out += ",\"leader\":";
  if (f.leader) {
    const LeaderView& l = *f.leader;
    out += '[';
    for (double v : {l.vl1.x(), l.vl1.y(), l.vl2.x(), l.vl2.y(), l.frame_angle, l.path_heading,
                     l.speed, l.turn_rate}) {
      if (out.back() != '[') out += ',';
      AppendFixed(out, v, 7);
    }
    out += ']';
  } else {
    out += "null";
  }
  out += ",\"agents\":[";
  for (std::size_t i = 0; i < f.agents.size(); ++i) {
    if (i) out += ',';
    const AgentView& a = f.agents[i];
    if (!a.heard) {
      out += "null";
      continue;
    }
    out += '[';
    AppendFixed(out, a.x, 7);
    out += ',';
    AppendFixed(out, a.y, 7);
    out += ',';
    AppendFixed(out, a.theta, 7);
    out += ',';
    AppendShort(out, a.pos_err, 4);
    out += ',';
    out += std::to_string((a.alive ? 1 : 0) | (a.detected ? 2 : 0));
    out += ']';
  }
  out += "],\"hist\":";
  AppendHistory(out, history);
  out += '}';
  return out;
}

}  // namespace swarm::view
