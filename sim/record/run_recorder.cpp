#include "sim/record/run_recorder.h"

#include <fcntl.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <limits>
#include <nlohmann/json.hpp>
#include <sstream>
#include <stdexcept>
#include <utility>

#include "sim/record/recording_resume.h"

extern char** environ;

#ifndef SWARM_SOURCE_DIR
#error "SWARM_SOURCE_DIR must be defined"
#endif

namespace swarm {
namespace {

nlohmann::json TimeOrNull(double t) {
  return t == SettleTracker::kNever ? nlohmann::json(nullptr) : nlohmann::json(t);
}

nlohmann::json FiniteOrNull(double x) {
  return std::isfinite(x) ? nlohmann::json(x) : nlohmann::json(nullptr);
}

}  // namespace

RunRecorder::RunRecorder(const std::string& dir, const Scenario& scenario,
                         std::optional<double> coverage_dt, std::optional<double> detection_hold_s,
                         const RecordingResume* resume)
    : dir_(dir),
      scenario_(scenario),
      settle_(static_cast<int>(scenario.AgentCount()), scenario.tolerance),
      last_(scenario.AgentCount()),
      coverage_dt_(coverage_dt.value_or(scenario.dt)) {
  std::error_code ec;
  std::filesystem::create_directories(dir, ec);
  if (ec) throw std::runtime_error(dir + ": cannot create directory: " + ec.message());
  if (scenario.surveillance.enabled) {
    tally_.emplace(scenario.surveillance, static_cast<int>(scenario.agents.size()), coverage_dt_,
                   detection_hold_s);
  }
  if (resume) {
    Resume(*resume);
    return;
  }
  agents_ = std::make_unique<AppendFile>(dir + "/agents.csv");
  leaders_ = std::make_unique<AppendFile>(dir + "/leaders.csv");
  mcap_ = std::make_unique<RunMcap>(dir + "/run.mcap", scenario);
  agents_->Append(AgentsCsvHeader(scenario));
  leaders_->Append(LeadersCsvHeader(scenario));
}

void RunRecorder::Resume(const RecordingResume& resume) {
  ResumedRecording info;
  // The settle times, the final rows and the tally, rebuilt from the rows in time order as
  // they are read, each formation beginning where it came into force (before the agents
  // of that time, as the realtime recorder writes the leaders first).
  std::size_t next = 0;
  auto begin_until = [&](double t) {
    for (; next < resume.segments.size() && resume.segments[next].t <= t; ++next) {
      const RecordingResume::Segment& s = resume.segments[next];
      BeginSegment(s.t, s.formation, s.members);
    }
  };
  std::optional<double> newest;
  const RecordedRun run = ReadRecording(dir_, scenario_, [&](const RecordedAgentRow& row) {
    if (newest && row.t < *newest) {
      ++info.late_rows;  // written late: the settle times and the tally never saw it
      return;
    }
    begin_until(row.t);
    newest = row.t;
    Observe(0, row.t, row.sample, std::lround(std::floor(row.t / coverage_dt_)));
  });
  begin_until(std::numeric_limits<double>::infinity());
  // A cut last line is no row: it goes before anything is appended.
  auto cut = [&](const char* name, const RecordedFile& file) {
    if (!file.exists) return;
    const std::string path = dir_ + "/" + name;
    if (::truncate(path.c_str(), static_cast<off_t>(file.whole_bytes)) != 0) {
      throw std::runtime_error(path + ": cannot cut its last line: " + std::strerror(errno));
    }
    if (file.cut) info.cut_files.push_back(name);
  };
  cut("agents.csv", run.agents_file);
  cut("leaders.csv", run.leaders_file);
  cut("events.csv", run.events_file);
  agents_ = std::make_unique<AppendFile>(dir_ + "/agents.csv", true);
  leaders_ = std::make_unique<AppendFile>(dir_ + "/leaders.csv", true);
  if (run.agents_file.whole_bytes == 0) agents_->Append(AgentsCsvHeader(scenario_));
  if (run.leaders_file.whole_bytes == 0) leaders_->Append(LeadersCsvHeader(scenario_));
  if (run.events_file.exists) {
    events_ = std::make_unique<AppendFile>(dir_ + "/events.csv", true);
    if (run.events_file.whole_bytes == 0) events_->Append(kEventsCsvHeader);
    events_noted_ = run.events;
  }
  mcap_ = std::make_unique<RunMcap>(dir_ + "/" + resume.mcap_file, scenario_);
  if (!formations_.empty()) mcap_->BeginFormation(formations_.back().second);
  info.agent_rows = run.agent_rows;
  info.leader_rows = run.leader_rows;
  info.events = static_cast<long>(run.events.size());
  info.newest_t = newest;
  if (run.last_leader_t && (!newest || *run.last_leader_t > *newest)) {
    info.newest_t = run.last_leader_t;
  }
  tally_after_gap_ = true;
  resumed_ = info;
}

// The AppendFiles write what is buffered when they go (a recorder destroyed by an
// exception keeps the rows it had).
RunRecorder::~RunRecorder() = default;

void RunRecorder::Bound(const AppendFile& file) {
  if (file.buffered() >= kFlushBytes) Flush();
}

void RunRecorder::Flush() {
  // run.mcap first, and the CSV files only ever here: what agents.csv holds on disk is
  // always a prefix of run.mcap's /swarm/agents (which also flushes by itself).
  mcap_->Flush();
  agents_->Flush();
  leaders_->Flush();
}

bool RunRecorder::ShouldWrite(long tick) const {
  return tick % scenario_.record_every == 0 || tick == scenario_.TickCount();
}

void RunRecorder::NoteEvent(const RunEvent& e) {
  if (!events_) {
    events_ = std::make_unique<AppendFile>(dir_ + "/events.csv");
    events_->Append(kEventsCsvHeader);
  }
  std::string detail = e.detail;
  for (char& c : detail) {
    if (c == ',' || c == '\n' || c == '\r') c = ' ';
  }
  AppendFormat(events_->buffer(), "%.17g,%s,%d,%lld,%s\n", e.t, e.what.c_str(), e.agent,
               static_cast<long long>(e.epoch), detail.c_str());
  // Events are few and matter most when a process dies: on disk at once.
  events_->Flush();
  events_noted_.push_back(e);
}

void RunRecorder::BeginFormation(double t, const Formation& formation,
                                 const std::vector<bool>& members) {
  BeginSegment(t, formation, members);
  mcap_->BeginFormation(formation);
}

void RunRecorder::BeginSegment(double t, const Formation& formation,
                               const std::vector<bool>& members) {
  members_ = members;
  segment_members_.push_back(members);
  settle_.BeginSegment(t);
  formations_.emplace_back(t, formation);
}

void RunRecorder::RecordLeaders(long tick, double t, const LeaderSnapshot& s) {
  if (!ShouldWrite(tick)) return;
  mcap_->RecordLeaders(t, s);
  if (scenario_.model == AgentModel::k3D) {
    // Both leaders fly at the VS altitude.
    const double z = s.vertical.z;
    AppendFormat(leaders_->buffer(),
                 "%.17g,%.17g,%.17g,%.17g,%.17g,%.17g,%.17g,%.17g,%.17g,%.17g\n", t,
                 s.leaders.vl1.p.x(), s.leaders.vl1.p.y(), z, s.leaders.vl2.p.x(),
                 s.leaders.vl2.p.y(), z, s.vs.frame_angle, s.vs.path_heading, s.vs.speed);
  } else {
    AppendFormat(leaders_->buffer(), "%.17g,%.17g,%.17g,%.17g,%.17g,%.17g,%.17g,%.17g\n", t,
                 s.leaders.vl1.p.x(), s.leaders.vl1.p.y(), s.leaders.vl2.p.x(), s.leaders.vl2.p.y(),
                 s.vs.frame_angle, s.vs.path_heading, s.vs.speed);
  }
  Bound(*leaders_);
}

void RunRecorder::Observe(long tick, double t, const AgentSample& a, long coverage_tick) {
  const bool three_d = scenario_.model == AgentModel::k3D;
  const int index = a.id - 1;
  settle_.Observe(index, t, three_d ? a.control_3d.pos_err : a.control.pos_err);
  last_[static_cast<std::size_t>(index)] = a;
  if (tally_) Tally(tick, t, a, coverage_tick);
}

void RunRecorder::RecordAgent(long tick, double t, const AgentSample& a, long coverage_tick) {
  const bool three_d = scenario_.model == AgentModel::k3D;
  Observe(tick, t, a, coverage_tick);
  if (!ShouldWrite(tick)) return;
  mcap_->RecordAgent(t, a);
  if (three_d) {
    WriteRow3D(t, a);
  } else {
    WriteRow(t, a);
  }
  Bound(*agents_);
}

void RunRecorder::RecordLateAgent(double t, const AgentSample& a) {
  mcap_->RecordAgent(t, a, /*scene=*/false);
  if (scenario_.model == AgentModel::k3D) {
    WriteRow3D(t, a);
  } else {
    WriteRow(t, a);
  }
  Bound(*agents_);
}

void RunRecorder::Tally(long tick, double t, const AgentSample& a, long coverage_tick) {
  const long group = coverage_tick >= 0 ? coverage_tick : tick;
  if (group != tally_tick_ && std::exchange(tally_after_gap_, false) && tally_tick_ >= 0) {
    // The first sample after a coordinator's restart: the ticks since the last one read
    // back are the gap, which nobody recorded (neither seen nor missed).
    tally_->EndTick();
    tally_->BeginTick(t);
    tally_tick_ = group;
  }
  if (group != tally_tick_) {
    tally_->EndTick();
    // Coverage ticks no agent reported in (realtime agents descheduled) are counted too:
    // by the agents' held readings, which see nothing once older than the hold, so a
    // stalled or lost swarm still shows as a gap.
    for (long g = tally_tick_ + 1; tally_tick_ >= 0 && g < group; ++g) {
      tally_->BeginTick(static_cast<double>(g) * coverage_dt_);
      tally_->EndTick();
    }
    tally_->BeginTick(t);
    tally_tick_ = group;
  }
  tally_->ObserveAgent(a.id, t, a.state.v, a.detected);
}

void RunRecorder::WriteRow(double t, const AgentSample& a) {
  const std::string mode =
      std::string(ControlModeName(a.control.mode)) + (a.control.saturated ? "+sat" : "");
  // Surveillance runs end the row with the detection flag.
  const char* detected = !tally_ ? "" : a.detected ? ",1" : ",0";
  AppendFormat(agents_->buffer(),
               "%.17g,%d,%.17g,%.17g,%.17g,%.17g,%.17g,%.17g,%.17g,%.17g,%.17g,%s%s\n", t, a.id,
               a.state.x, a.state.y, a.state.theta, a.state.v, a.control.input.omega,
               a.control.input.u, a.control.errors.e_l, a.control.errors.e_theta, a.control.pos_err,
               mode.c_str(), detected);
}

void RunRecorder::WriteRow3D(double t, const AgentSample& a) {
  const std::string mode =
      std::string(ControlMode3DName(a.control_3d.mode)) + (a.control_3d.saturated ? "+sat" : "");
  const Unicycle3DState& z = a.state_3d;
  const Unicycle3DInput& in = a.control_3d.input;
  const Eigen::Vector3d& e = a.control_3d.E;
  AppendFormat(agents_->buffer(),
               "%.17g,%d,%.17g,%.17g,%.17g,%.17g,%.17g,%.17g,%.17g,%.17g,%.17g,%.17g,%.17g,%.17g,"
               "%.17g,%s\n",
               t, a.id, z.x, z.y, z.z, z.theta, z.phi, z.v, in.omega, in.tau, in.u, e.x(), e.y(),
               e.z(), a.control_3d.pos_err, mode.c_str());
}

RunSummary RunRecorder::Finish(double wall_time_s,
                               const std::optional<StreamedRecordingStats>& streamed) {
  agents_->Close();
  leaders_->Close();
  mcap_->Finish();

  RunSummary summary;
  summary.scenario = scenario_.name;
  summary.wall_time_s = wall_time_s;
  summary.all_settled = true;
  summary.model = scenario_.model;
  const bool three_d = scenario_.model == AgentModel::k3D;
  nlohmann::json j;
  j["scenario"] = scenario_.name;
  j["model"] = AgentModelName(scenario_.model);
  j["dt"] = coverage_dt_;
  j["duration"] = scenario_.duration;
  j["tolerance"] = scenario_.tolerance;
  j["wall_time_s"] = wall_time_s;
  j["formation_changes"] = nlohmann::json::array();
  j["slots"] = nlohmann::json::object();
  for (const auto& [t, f] : formations_) {
    nlohmann::json slots = nlohmann::json::array();
    for (std::size_t i = 0; i < f.slots.size(); ++i) {
      nlohmann::json slot = {{"id", i + 1}, {"d", f.slots[i].d}, {"alpha", f.slots[i].alpha}};
      if (three_d) slot["z"] = f.slots[i].z;
      slots.push_back(slot);
    }
    // Each change carries its own slots: a formation that comes back (line, hexagon, line)
    // may come back with its slots handed out otherwise (`assignment: min_travel`), which
    // "slots" by name (the last one of that name) cannot tell.
    j["formation_changes"].push_back({{"t", t}, {"formation", f.name}, {"slots", slots}});
    j["slots"][f.name] = slots;
  }
  j["agents"] = nlohmann::json::array();
  for (std::size_t i = 0; i < scenario_.AgentCount(); ++i) {
    AgentSummary a;
    a.id = static_cast<int>(i) + 1;
    if (three_d) {
      a.final_E = last_[i].control_3d.E;
      a.final_pos_err = last_[i].control_3d.pos_err;
    } else {
      a.final_e_l = last_[i].control.errors.e_l;
      a.final_e_theta = last_[i].control.errors.e_theta;
      a.final_pos_err = last_[i].control.pos_err;
    }
    a.settle_time = settle_.SettleTime(static_cast<int>(i));
    // An agent out of the final formation (lost, left) has no slot to settle at.
    a.member = members_.empty() || members_[i];
    if (a.member) {
      summary.max_final_pos_err = std::max(summary.max_final_pos_err, a.final_pos_err);
      summary.all_settled = summary.all_settled && a.settle_time != SettleTracker::kNever;
    }
    summary.agents.push_back(a);
    // Per segment: settle_time counts from the segment's start (settled_at is the run
    // time), end_pos_err is the agent's last pos_err in it.
    nlohmann::json seg = nlohmann::json::array();
    for (const auto& s : settle_.segments()) {
      const double at = s.settle_time[i];
      seg.push_back({{"start", s.start},
                     {"settle_time", at == SettleTracker::kNever ? nlohmann::json(nullptr)
                                                                 : nlohmann::json(at - s.start)},
                     {"settled_at", TimeOrNull(at)},
                     {"end_pos_err", FiniteOrNull(s.end_pos_err[i])}});
    }
    nlohmann::json row = {{"id", a.id}};
    if (three_d) {
      row["final_E"] = {a.final_E.x(), a.final_E.y(), a.final_E.z()};
    } else {
      row["final_e_l"] = a.final_e_l;
      row["final_e_theta"] = a.final_e_theta;
    }
    row["final_pos_err"] = a.final_pos_err;
    if (!a.member) row["member"] = false;
    row["settle_time"] = TimeOrNull(a.settle_time);
    row["segments"] = seg;
    j["agents"].push_back(row);
  }
  j["max_final_pos_err"] = summary.max_final_pos_err;
  j["all_settled"] = summary.all_settled;
  j["segments"] = nlohmann::json::array();
  const auto& segments = settle_.segments();
  for (std::size_t k = 0; k < segments.size(); ++k) {
    const SettleTracker::Segment& s = segments[k];
    SegmentSummary seg;
    seg.formation = k < formations_.size() ? formations_[k].second.name : std::string();
    seg.start = s.start;
    seg.end = s.end;
    seg.settled = true;
    double last_settled = s.start;
    const std::vector<bool>& members =
        k < segment_members_.size() ? segment_members_[k] : std::vector<bool>();
    for (std::size_t i = 0; i < s.end_pos_err.size(); ++i) {
      // Members of this segment that reported in it.
      if ((!members.empty() && !members[i]) || std::isnan(s.end_pos_err[i])) continue;
      seg.worst_end_pos_err = std::max(seg.worst_end_pos_err, s.end_pos_err[i]);
      if (s.settle_time[i] == SettleTracker::kNever) {
        seg.settled = false;
      } else {
        last_settled = std::max(last_settled, s.settle_time[i]);
      }
    }
    seg.settle_time = seg.settled ? last_settled - s.start : std::nan("");
    j["segments"].push_back({{"formation", seg.formation},
                             {"start", seg.start},
                             {"end", seg.end},
                             {"worst_end_pos_err", seg.worst_end_pos_err},
                             {"settled", seg.settled},
                             {"settle_time", FiniteOrNull(seg.settle_time)}});
    summary.segments.push_back(seg);
  }
  if (!events_noted_.empty()) {
    j["events"] = nlohmann::json::array();
    for (const RunEvent& e : events_noted_) {
      nlohmann::json row = {{"t", e.t}, {"event", e.what}};
      if (e.agent > 0) row["agent"] = e.agent;
      if (e.epoch >= 0) row["epoch"] = e.epoch;
      if (!e.detail.empty()) row["detail"] = e.detail;
      j["events"].push_back(row);
    }
  }
  if (tally_) {
    tally_->EndTick();
    const SurveillanceSetup& sv = scenario_.surveillance;
    SurveillanceSummary& ss = summary.surveillance;
    ss.enabled = true;
    ss.agents = static_cast<int>(scenario_.agents.size());
    ss.coverage = tally_->coverage().CoverageFraction();
    ss.longest_gap_s = tally_->coverage().LongestGapS();
    ss.min_speed = tally_->min_speed();
    ss.max_speed = tally_->max_speed();
    for (long b : tally_->speed_breach_ticks()) ss.speed_breach_ticks += b;
    const double gap_start = tally_->coverage().LongestGapStartS();
    j["surveillance"] = {
        {"case", SurveillanceCaseName(sv.planned_case)},
        {"n_star", sv.n_star},
        {"n_naive", sv.n_naive},
        {"agents", ss.agents},
        {"count_from_plan", sv.count_from_plan},
        {"spares", sv.spares},
        {"spacing", sv.half_circle ? "half" : "full"},
        {"radius", sv.radius},
        {"frame_rate", sv.frame_rate},
        {"theta_rate_range", {sv.theta_rate_min, sv.theta_rate_max}},
        {"v_min", sv.v_min},
        {"v_max", sv.v_max},
        {"sensor",
         {{"gamma", sv.sensor.gamma}, {"l_min", sv.sensor.l_min}, {"l_max", sv.sensor.l_max}}},
        {"coverage", ss.coverage},
        {"longest_gap_s", ss.longest_gap_s},
        {"longest_gap_start_s",
         std::isnan(gap_start) ? nlohmann::json(nullptr) : nlohmann::json(gap_start)},
        {"min_speed", ss.min_speed},
        {"max_speed", ss.max_speed},
        {"speed_breach_ticks", ss.speed_breach_ticks},
        {"agent_detection_fraction", tally_->DetectionFractions()}};
  }
  if (streamed) {
    j["recording"] = {{"reorder_window_s", streamed->reorder_window_s},
                      {"late_agent_samples", streamed->late_agent_samples},
                      {"missing_agent_steps", streamed->missing_agent_steps},
                      {"late_leader_samples", streamed->late_leader_samples},
                      {"max_lag_s", streamed->max_lag_s}};
    if (!streamed->gaps.empty()) {
      auto time_or_null = [](const std::optional<double>& t) {
        return t ? nlohmann::json(*t) : nlohmann::json(nullptr);
      };
      nlohmann::json gaps = nlohmann::json::array();
      for (const RecordingGap& g : streamed->gaps) {
        nlohmann::json gap = {{"start", time_or_null(g.start)},
                              {"end", time_or_null(g.end)},
                              {"cause", "coordinator restarted"}};
        if (g.start && g.end) gap["length_s"] = *g.end - *g.start;
        gaps.push_back(gap);
      }
      j["recording"]["gaps"] = gaps;
    }
    if (!streamed->mcap_files.empty()) j["recording"]["mcap_files"] = streamed->mcap_files;
  }
  const std::string path = dir_ + "/summary.json";
  std::ofstream out(path);
  out << j.dump(2) << '\n';
  if (!out) throw std::runtime_error(path + ": write failed");
  return summary;
}

std::string FormatRunSummary(const RunSummary& s, double tolerance) {
  std::ostringstream os;
  os << "scenario " << s.scenario << ": " << s.agents.size() << " agents, wall time "
     << s.wall_time_s << " s\n";
  const bool three_d = s.model == AgentModel::k3D;
  if (three_d) {
    os << "  agent   final pos_err [m]   final E [m] (x, y, z)                  settled (<"
       << tolerance << " m) at\n";
  } else {
    os << "  agent   final pos_err [m]   final e_l [m^2]   final e_theta [rad]   settled (<"
       << tolerance << " m) at\n";
  }
  char line[160];
  for (const auto& a : s.agents) {
    char settled[32];
    if (!a.member) {
      std::snprintf(settled, sizeof settled, "out of the formation");
    } else if (a.settle_time == SettleTracker::kNever) {
      std::snprintf(settled, sizeof settled, "never");
    } else {
      std::snprintf(settled, sizeof settled, "%.2f s", a.settle_time);
    }
    if (three_d) {
      std::snprintf(line, sizeof line, "  %5d   %17.3e   %11.3e %11.3e %11.3e       %s\n", a.id,
                    a.final_pos_err, a.final_E.x(), a.final_E.y(), a.final_E.z(), settled);
    } else {
      std::snprintf(line, sizeof line, "  %5d   %17.3e   %15.3e   %19.3e   %s\n", a.id,
                    a.final_pos_err, a.final_e_l, a.final_e_theta, settled);
    }
    os << line;
  }
  os << (s.all_settled ? "  all agents settled within " : "  not all agents settled within ")
     << tolerance << " m; max final pos_err " << s.max_final_pos_err << " m\n";
  // Each formation segment: how it ended, its settle time counted from its own start.
  for (const SegmentSummary& seg : s.segments) {
    std::snprintf(line, sizeof line, "  %-12s %7.2f-%7.2f s: worst pos_err at its end %.3e m, ",
                  seg.formation.c_str(), seg.start, seg.end, seg.worst_end_pos_err);
    os << line;
    if (seg.settled) {
      std::snprintf(line, sizeof line, "settled %.2f s after it began\n", seg.settle_time);
      os << line;
    } else {
      os << "not settled (< " << tolerance << " m) by its end\n";
    }
  }
  if (s.surveillance.enabled) {
    const SurveillanceSummary& v = s.surveillance;
    os << "  surveillance: " << v.agents << " UAVs, coverage " << v.coverage << ", longest gap "
       << v.longest_gap_s << " s, speeds [" << v.min_speed << ", " << v.max_speed << "] m/s, "
       << v.speed_breach_ticks << " agent-ticks outside the band\n";
  }
  return os.str();
}

int PlotRun(const std::string& dir) {
  // posix_spawn rather than system(): no shell, so any run folder name is safe.
  const std::string script = std::string(SWARM_SOURCE_DIR) + "/scripts/plot_run.py";
  std::string python = "/usr/bin/python3";
  std::vector<char*> argv = {python.data(), const_cast<char*>(script.c_str()),
                             const_cast<char*>(dir.c_str()), nullptr};
  posix_spawn_file_actions_t actions;
  posix_spawn_file_actions_init(&actions);
  // The script lists the files it wrote; swarm-sim reports them itself.
  posix_spawn_file_actions_addopen(&actions, 1, "/dev/null", O_WRONLY, 0);
  pid_t pid = 0;
  const int rc = posix_spawn(&pid, python.c_str(), &actions, nullptr, argv.data(), environ);
  posix_spawn_file_actions_destroy(&actions);
  if (rc != 0) return 1;
  int status = 0;
  while (waitpid(pid, &status, 0) < 0) {
    if (errno != EINTR) return 1;
  }
  return WIFEXITED(status) && WEXITSTATUS(status) == 0 ? 0 : 1;
}

}  // namespace swarm
