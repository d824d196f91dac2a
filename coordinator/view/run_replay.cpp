#include "coordinator/view/run_replay.h"

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <limits>
#include <map>
#include <nlohmann/json.hpp>
#include <sstream>
#include <stdexcept>

namespace swarm::view {
namespace {

// Replayed run times are refused beyond this (no recorded run comes near it).
constexpr double kMaxReplayTimeS = 1e9;

// More agents than any run could have: a corrupt id must not allocate gigabytes.
constexpr long kMaxAgentId = 100000;
constexpr double kLostAfterS = 1.5;  // as the live view's lease
constexpr double kTimeSlack = 1e-9;

class CsvFile {
 public:
  explicit CsvFile(const std::string& path) : path_(path), in_(path) {
    if (!in_) throw std::runtime_error(path + ": cannot open: " + std::strerror(errno));
    std::string header;
    if (!std::getline(in_, header)) throw std::runtime_error(path + ": empty (no header)");
    line_ = 1;
    Split(header, names_);
  }

  /// The index of column `name`; -1 if absent and !required.
  int Column(const std::string& name, bool required = true) const {
    const auto it = std::find(names_.begin(), names_.end(), name);
    if (it != names_.end()) return static_cast<int>(it - names_.begin());
    if (required) throw std::runtime_error(path_ + ": no column " + name);
    return -1;
  }

  bool Next() {
    std::string text;
    while (std::getline(in_, text)) {
      ++line_;
      if (text.empty()) continue;
      Split(text, fields_);
      if (fields_.size() != names_.size()) {
        Fail("has " + std::to_string(fields_.size()) + " fields, the header " +
             std::to_string(names_.size()));
      }
      return true;
    }
    return false;
  }

  double Number(int column) const {
    const std::string& s = fields_[static_cast<std::size_t>(column)];
    char* end = nullptr;
    errno = 0;
    const double v = std::strtod(s.c_str(), &end);
    if (s.empty() || end != s.c_str() + s.size() || errno == ERANGE) {
      Fail(names_[static_cast<std::size_t>(column)] + " = '" + s + "': not a number");
    }
    return v;
  }

  [[noreturn]] void Fail(const std::string& why) const {
    throw std::runtime_error(path_ + ":" + std::to_string(line_) + ": " + why);
  }

 private:
  static void Split(const std::string& line, std::vector<std::string>& out) {
    out.clear();
    std::size_t start = 0;
    while (true) {
      const std::size_t comma = line.find(',', start);
      out.push_back(line.substr(start, comma - start));
      if (comma == std::string::npos) break;
      start = comma + 1;
    }
    if (!out.empty() && !out.back().empty() && out.back().back() == '\r') out.back().pop_back();
  }

  std::string path_;
  std::ifstream in_;
  long line_ = 0;
  std::vector<std::string> names_;
  std::vector<std::string> fields_;
};

struct FormationChange {
  double t = 0.0;
  std::string name;
  std::vector<Slot> slots;
};

struct Summary {
  bool present = false;
  std::string scenario;
  AgentModel model = AgentModel::k2D;
  double dt = 0.0;
  double duration = 0.0;
  int agents = 0;
  std::optional<SensorParams> sensor;
  std::vector<FormationChange> changes;
};

Summary ReadSummary(const std::string& path) {
  Summary s;
  std::ifstream in(path);
  if (!in) return s;
  try {
    const nlohmann::json j = nlohmann::json::parse(in);
    s.present = true;
    s.scenario = j.value("scenario", "");
    s.model = j.value("model", "2d") == "3d" ? AgentModel::k3D : AgentModel::k2D;
    s.dt = j.value("dt", 0.0);
    s.duration = j.value("duration", 0.0);
    if (j.contains("agents") && j["agents"].is_array())
      s.agents = static_cast<int>(j["agents"].size());
    if (j.contains("surveillance") && j["surveillance"].contains("sensor")) {
      const auto& js = j["surveillance"]["sensor"];
      SensorParams p;
      p.gamma = js.at("gamma").get<double>();
      p.l_min = js.at("l_min").get<double>();
      p.l_max = js.at("l_max").get<double>();
      s.sensor = p;
    }
    for (const auto& c : j.value("formation_changes", nlohmann::json::array())) {
      FormationChange change{c.at("t").get<double>(), c.at("formation").get<std::string>(), {}};
      // A change's own slots; recordings before they had them: the slots by name.
      const auto& slots = c.contains("slots") ? c.at("slots") : j.at("slots").at(change.name);
      for (const auto& slot : slots) {
        change.slots.push_back(
            {slot.at("d").get<double>(), slot.at("alpha").get<double>(), slot.value("z", 0.0)});
      }
      s.changes.push_back(std::move(change));
    }
  } catch (const nlohmann::json::exception& e) {
    throw std::runtime_error(path + ": " + e.what());
  }
  std::stable_sort(s.changes.begin(), s.changes.end(),
                   [](const auto& a, const auto& b) { return a.t < b.t; });
  return s;
}

struct AgentRow {
  double t;
  int id;
  AgentView view;
};

std::vector<AgentRow> ReadAgents(const std::string& path) {
  CsvFile csv(path);
  const int t = csv.Column("t"), id = csv.Column("agent"), x = csv.Column("x"), y = csv.Column("y"),
            theta = csv.Column("theta"), err = csv.Column("pos_err"),
            detected = csv.Column("detected", false);
  std::vector<AgentRow> rows;
  while (csv.Next()) {
    const double agent = csv.Number(id);
    if (!(agent >= 1 && agent <= kMaxAgentId) || agent != std::floor(agent)) {
      csv.Fail("agent = " + std::to_string(agent) + ": must be an integer in 1.." +
               std::to_string(kMaxAgentId));
    }
    AgentRow r{csv.Number(t), static_cast<int>(agent), {}};
    if (!std::isfinite(r.t)) csv.Fail("t is not finite");
    r.view.heard = true;
    r.view.t = r.t;
    r.view.x = csv.Number(x);
    r.view.y = csv.Number(y);
    r.view.theta = csv.Number(theta);
    r.view.pos_err = csv.Number(err);
    r.view.detected = detected >= 0 && csv.Number(detected) != 0.0;
    if (!rows.empty() && r.t < rows.back().t) csv.Fail("t goes back in time");
    rows.push_back(r);
  }
  return rows;
}

std::vector<LeaderView> ReadLeaders(const std::string& path) {
  CsvFile csv(path);
  const int t = csv.Column("t"), x1 = csv.Column("vl1_x"), y1 = csv.Column("vl1_y"),
            x2 = csv.Column("vl2_x"), y2 = csv.Column("vl2_y"), frame = csv.Column("frame_angle"),
            psi = csv.Column("path_heading"), speed = csv.Column("speed");
  std::vector<LeaderView> rows;
  while (csv.Next()) {
    LeaderView l;
    l.t = csv.Number(t);
    if (!std::isfinite(l.t) || std::abs(l.t) > kMaxReplayTimeS) {
      csv.Fail("t is not a finite time within +-1e9 s");
    }
    if (!rows.empty() && l.t <= rows.back().t) csv.Fail("t does not increase");
    l.vl1 = {csv.Number(x1), csv.Number(y1)};
    l.vl2 = {csv.Number(x2), csv.Number(y2)};
    l.frame_angle = csv.Number(frame);
    l.path_heading = csv.Number(psi);
    l.speed = csv.Number(speed);
    rows.push_back(l);
  }
  if (rows.empty()) throw std::runtime_error(path + ": no rows");
  // The recording has psi, not psi': the turn rate between rows.
  for (std::size_t k = 0; k < rows.size(); ++k) {
    const std::size_t a = k == 0 ? 0 : k - 1,
                      b = k == 0 ? std::min<std::size_t>(1, rows.size() - 1) : k;
    rows[k].turn_rate =
        a == b ? 0.0 : (rows[b].path_heading - rows[a].path_heading) / (rows[b].t - rows[a].t);
  }
  return rows;
}

}  // namespace

RunReplay LoadRunReplay(const std::string& run_dir) {
  const Summary summary = ReadSummary(run_dir + "/summary.json");
  const std::vector<LeaderView> leaders = ReadLeaders(run_dir + "/leaders.csv");
  const std::vector<AgentRow> agents = ReadAgents(run_dir + "/agents.csv");

  RunReplay replay;
  ViewSetup& setup = replay.setup;
  setup.scenario = summary.scenario.empty() ? run_dir : summary.scenario;
  setup.model = summary.model;
  int n = summary.agents;
  for (const auto& r : agents) n = std::max(n, r.id);
  if (n < 1) throw std::runtime_error(run_dir + "/agents.csv: no agents");
  setup.agent_count = n;
  setup.dt = summary.dt > 0.0 ? summary.dt : leaders.size() > 1 ? leaders[1].t - leaders[0].t : 1.0;
  setup.duration = summary.duration > 0.0 ? summary.duration : leaders.back().t;
  setup.lockstep = true;
  setup.sensor = summary.sensor;
  // Rows no closer than the recording's own spacing.
  const double spacing = leaders.size() > 1 ? leaders[1].t - leaders[0].t : setup.dt;
  setup.history_period = std::max(setup.history_period, spacing);

  std::vector<AgentView> current(static_cast<std::size_t>(n));
  std::size_t next_agent = 0;
  std::size_t change = 0;
  double next_row_t = leaders.front().t;
  for (const LeaderView& l0 : leaders) {
    ViewFrame f;
    f.leader = l0;
    LeaderView& l = *f.leader;
    const double tick = std::max(0.0, std::round(l.t / setup.dt));
    if (!(tick < 1e15)) {
      throw std::runtime_error(run_dir + ": t = " + std::to_string(l.t) +
                               " over dt = " + std::to_string(setup.dt) + " is beyond any tick");
    }
    l.tick = static_cast<std::uint64_t>(tick);
    while (change + 1 < summary.changes.size() &&
           summary.changes[change + 1].t <= l.t + kTimeSlack) {
      ++change;
    }
    if (!summary.changes.empty() && summary.changes[change].t <= l.t + kTimeSlack) {
      l.epoch = static_cast<std::uint32_t>(change);
      f.formation = summary.changes[change].name;
      f.slots = summary.changes[change].slots;
    }
    f.tick = l.tick;
    f.t = l.t;
    f.epoch = l.epoch;
    f.wall_s = std::numeric_limits<double>::quiet_NaN();  // not recorded per row
    while (next_agent < agents.size() && agents[next_agent].t <= l.t + kTimeSlack) {
      const AgentRow& r = agents[next_agent++];
      current[static_cast<std::size_t>(r.id - 1)] = r.view;
    }
    f.agents = current;
    for (auto& a : f.agents) a.alive = a.heard && l.t - a.t <= kLostAfterS;
    if (l.t + kTimeSlack >= next_row_t) {
      HistoryRow row;
      row.index = replay.history.size();
      row.t = l.t;
      const float nan = std::numeric_limits<float>::quiet_NaN();
      for (const auto& a : f.agents) {
        if (a.heard) {
          row.values.insert(row.values.end(), {static_cast<float>(a.x), static_cast<float>(a.y),
                                               static_cast<float>(a.pos_err)});
        } else {
          row.values.insert(row.values.end(), {nan, nan, nan});
        }
      }
      replay.history.push_back(std::move(row));
      // The next multiple of the period after l.t, in closed form (a loop of additions
      // would not end on a jump in t that dwarfs the period).
      next_row_t =
          leaders.front().t +
          (std::floor((l.t + kTimeSlack - leaders.front().t) / setup.history_period) + 1.0) *
              setup.history_period;
    }
    replay.frames.push_back(std::move(f));
  }
  return replay;
}

}  // namespace swarm::view
