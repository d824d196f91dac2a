#include "sim/record/recording_resume.h"

#include <array>
#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <limits>
#include <string_view>

namespace swarm {
namespace {

std::vector<std::string_view> Split(std::string_view line) {
  std::vector<std::string_view> fields;
  std::size_t begin = 0;
  while (true) {
    const std::size_t comma = line.find(',', begin);
    if (comma == std::string_view::npos) {
      fields.push_back(line.substr(begin));
      return fields;
    }
    fields.push_back(line.substr(begin, comma - begin));
    begin = comma + 1;
  }
}

// A %.17g field: every double RunRecorder writes reads back exactly (nan and inf too).
bool ParseNumber(std::string_view text, double* out) {
  if (text.empty() || text.size() > 64) return false;
  const std::string s(text);
  char* end = nullptr;
  errno = 0;
  const double x = std::strtod(s.c_str(), &end);
  if (end != s.c_str() + s.size() || errno == ERANGE) return false;
  *out = x;
  return true;
}

bool ParseInteger(std::string_view text, long min, long max, long* out) {
  if (text.empty() || text.size() > 20) return false;
  const std::string s(text);
  char* end = nullptr;
  errno = 0;
  const long x = std::strtol(s.c_str(), &end, 10);
  if (end != s.c_str() + s.size() || errno == ERANGE || x < min || x > max) return false;
  *out = x;
  return true;
}

std::string Quoted(std::string_view text) {
  std::string s(text.substr(0, 40));
  return s + (text.size() > 40 ? "..." : "");
}

// Reads `path` a line at a time (a long run's agents.csv is too big to hold): checks the
// header and passes each whole row after it, without its newline, to on_row(row, line
// number). A last line without its newline is no row. Returns the file's facts; a file
// that does not exist has exists = false (`required`: an error).
template <class OnRow>
RecordedFile ReadRows(const std::string& path, const std::string& header, bool required,
                      OnRow&& on_row) {
  RecordedFile file;
  std::ifstream in(path, std::ios::binary);
  if (!in) {
    if (required) throw RecordingReadError(path + ": cannot read: " + std::strerror(errno));
    return file;
  }
  file.exists = true;
  std::string line;
  std::size_t number = 0;
  while (std::getline(in, line)) {
    if (in.eof()) {  // no newline after it: cut by the kill
      file.cut = !line.empty();
      break;
    }
    ++number;
    if (number == 1) {
      if (line + "\n" != header) {
        throw RecordingReadError(path + ":1: header = " + Quoted(line) + ": must be " +
                                 header.substr(0, header.size() - 1) +
                                 " (another model, or not this recorder's file)");
      }
    } else {
      on_row(line, number);
    }
    file.whole_bytes += line.size() + 1;
  }
  if (in.bad()) throw RecordingReadError(path + ": cannot read: " + std::strerror(errno));
  return file;
}

}  // namespace

std::string AgentsCsvHeader(const Scenario& scenario) {
  if (scenario.model == AgentModel::k3D) {
    return "t,agent,x,y,z,theta,phi,v,omega,tau,u,ex,ey,ez,pos_err,mode\n";
  }
  // Surveillance runs add whether the agent's sensor sees the target.
  return scenario.surveillance.enabled
             ? "t,agent,x,y,theta,v,omega,u,e_l,e_theta,pos_err,mode,detected\n"
             : "t,agent,x,y,theta,v,omega,u,e_l,e_theta,pos_err,mode\n";
}

std::string LeadersCsvHeader(const Scenario& scenario) {
  return scenario.model == AgentModel::k3D
             ? "t,vl1_x,vl1_y,vl1_z,vl2_x,vl2_y,vl2_z,frame_angle,path_heading,speed\n"
             : "t,vl1_x,vl1_y,vl2_x,vl2_y,frame_angle,path_heading,speed\n";
}

std::optional<std::string> ParseAgentRow(const std::string& line, const Scenario& scenario,
                                         RecordedAgentRow* row) {
  const std::string header = AgentsCsvHeader(scenario);
  const std::vector<std::string_view> names =
      Split(std::string_view(header).substr(0, header.size() - 1));
  const std::vector<std::string_view> fields = Split(line);
  if (fields.size() != names.size()) {
    return std::to_string(fields.size()) + " columns: must have " + std::to_string(names.size()) +
           " (" + header.substr(0, header.size() - 1) + ")";
  }
  std::array<double, 16> x{};  // the most columns: a 3D row's 16
  if (fields.size() > x.size()) return "too many columns";
  long id = 0;
  for (std::size_t i = 0; i < fields.size(); ++i) {
    const std::string_view name = names[i];
    if (name == "mode" || name == "detected") continue;
    if (name == "agent") {
      if (!ParseInteger(fields[i], 1, static_cast<long>(scenario.AgentCount()), &id)) {
        return "agent = " + Quoted(fields[i]) + ": must be an agent id 1.." +
               std::to_string(scenario.AgentCount());
      }
      continue;
    }
    if (!ParseNumber(fields[i], &x[i])) {
      return std::string(name) + " = " + Quoted(fields[i]) + ": must be a number";
    }
  }
  AgentSample& a = row->sample;
  a = AgentSample{};
  a.id = static_cast<int>(id);
  row->t = x[0];
  if (!std::isfinite(row->t)) return "t = " + Quoted(fields[0]) + ": must be finite";
  const bool three_d = scenario.model == AgentModel::k3D;
  std::string_view mode = fields[three_d ? 15 : 11];
  const std::string_view sat = "+sat";
  const bool saturated = mode.size() > sat.size() && mode.substr(mode.size() - sat.size()) == sat;
  if (saturated) mode.remove_suffix(sat.size());
  if (three_d) {
    a.model = AgentModel::k3D;
    a.state_3d = Unicycle3DState{x[2], x[3], x[4], x[5], x[6], x[7]};
    a.control_3d.input = Unicycle3DInput{x[8], x[9], x[10]};
    a.control_3d.E = Eigen::Vector3d(x[11], x[12], x[13]);
    a.control_3d.pos_err = x[14];
    a.control_3d.saturated = saturated;
    const auto m = ControlMode3DFromName(mode);
    if (!m) return "mode = " + Quoted(fields[15]) + ": not a mode of the 3D law";
    a.control_3d.mode = *m;
    return std::nullopt;
  }
  a.state = UnicycleState{x[2], x[3], x[4], x[5]};
  a.control.input = UnicycleInput{x[6], x[7]};
  a.control.errors.e_l = x[8];
  a.control.errors.e_theta = x[9];
  a.control.pos_err = x[10];
  a.control.saturated = saturated;
  const auto m = ControlModeFromName(mode);
  if (!m) return "mode = " + Quoted(fields[11]) + ": not a mode of the 2D law";
  a.control.mode = *m;
  if (scenario.surveillance.enabled) {
    if (fields[12] != "0" && fields[12] != "1") {
      return "detected = " + Quoted(fields[12]) + ": must be 0 or 1";
    }
    a.detected = fields[12] == "1";
  }
  return std::nullopt;
}

RecordedRun ReadRecording(const std::string& dir, const Scenario& scenario,
                          const std::function<void(const RecordedAgentRow&)>& on_agent_row) {
  RecordedRun run;
  const std::string agents_path = dir + "/agents.csv";
  RecordedAgentRow row;
  run.agents_file = ReadRows(
      agents_path, AgentsCsvHeader(scenario), true, [&](const std::string& line, std::size_t n) {
        if (auto why = ParseAgentRow(line, scenario, &row)) {
          throw RecordingReadError(agents_path + ":" + std::to_string(n) + ": " + *why);
        }
        ++run.agent_rows;
        on_agent_row(row);
      });
  // leaders.csv: checked row by row; its last t is all a continuation needs.
  const std::string leaders_path = dir + "/leaders.csv";
  const std::string leaders_header = LeadersCsvHeader(scenario);
  const std::size_t leader_columns =
      Split(std::string_view(leaders_header).substr(0, leaders_header.size() - 1)).size();
  run.leaders_file =
      ReadRows(leaders_path, leaders_header, true, [&](const std::string& line, std::size_t n) {
        const std::vector<std::string_view> fields = Split(line);
        const std::string where = leaders_path + ":" + std::to_string(n) + ": ";
        if (fields.size() != leader_columns) {
          throw RecordingReadError(where + std::to_string(fields.size()) + " columns: must have " +
                                   std::to_string(leader_columns));
        }
        double t = 0.0;
        for (std::size_t i = 0; i < fields.size(); ++i) {
          double x = 0.0;
          if (!ParseNumber(fields[i], &x)) {
            throw RecordingReadError(where + "column " + std::to_string(i + 1) + " = " +
                                     Quoted(fields[i]) + ": must be a number");
          }
          if (i == 0) t = x;
        }
        if (!std::isfinite(t)) throw RecordingReadError(where + "t: must be finite");
        if (run.last_leader_t && t < *run.last_leader_t) {
          throw RecordingReadError(where + "t = " + Quoted(fields[0]) +
                                   ": before the row above (leaders.csv is in time order)");
        }
        run.last_leader_t = t;
        ++run.leader_rows;
      });
  // events.csv: written only once something happened.
  const std::string events_path = dir + "/events.csv";
  run.events_file =
      ReadRows(events_path, kEventsCsvHeader, false, [&](const std::string& line, std::size_t n) {
        const std::vector<std::string_view> fields = Split(line);
        const std::string where = events_path + ":" + std::to_string(n) + ": ";
        if (fields.size() != 5) {
          throw RecordingReadError(where + std::to_string(fields.size()) +
                                   " columns: must have 5 (t,event,agent,epoch,detail)");
        }
        RunEvent e;
        long agent = 0;
        long epoch = 0;
        if (!ParseNumber(fields[0], &e.t) || !std::isfinite(e.t)) {
          throw RecordingReadError(where + "t = " + Quoted(fields[0]) +
                                   ": must be a finite number");
        }
        if (fields[1].empty()) throw RecordingReadError(where + "event: must not be empty");
        if (!ParseInteger(fields[2], 0, static_cast<long>(scenario.AgentCount()), &agent)) {
          throw RecordingReadError(where + "agent = " + Quoted(fields[2]) + ": must be 0..N (" +
                                   std::to_string(scenario.AgentCount()) + ")");
        }
        if (!ParseInteger(fields[3], -1, std::numeric_limits<std::uint32_t>::max(), &epoch)) {
          throw RecordingReadError(where + "epoch = " + Quoted(fields[3]) +
                                   ": must be -1 (none) or an epoch");
        }
        e.what = std::string(fields[1]);
        e.agent = static_cast<int>(agent);
        e.epoch = epoch;
        e.detail = std::string(fields[4]);
        run.events.push_back(e);
      });
  return run;
}

}  // namespace swarm
