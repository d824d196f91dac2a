#include "coordinator/journal/coordinator_journal.h"

#include <fcntl.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstring>
#include <fstream>
#include <limits>
#include <nlohmann/json.hpp>
#include <sstream>
#include <utility>

namespace swarm {
namespace {

using nlohmann::json;

constexpr const char* kFormat = "swarm-coordinator journal";
constexpr int kVersion = 1;

// Reads the fields of one journal line; every message names the file, the line and the
// field.
class LineReader {
 public:
  LineReader(const std::string& file, std::size_t line, const json& object)
      : where_(file + ":" + std::to_string(line)), object_(object) {}

  /// "FILE:LINE: field: rule", or "FILE:LINE: field = value: rule" for a rule that
  /// begins with the value ("= 3: must be ...").
  [[noreturn]] void Fail(const std::string& field, const std::string& rule) const {
    throw JournalError(where_ + ": " + field + (rule.rfind("= ", 0) == 0 ? " " : ": ") + rule);
  }

  static std::string Shown(const json& v) {
    std::string s = v.dump();
    if (s.size() > 40) s = s.substr(0, 37) + "...";
    return s;
  }

  const json& Member(const json& object, const std::string& field, const char* key) const {
    const auto it = object.find(key);
    if (it == object.end()) Fail(field, "missing");
    return *it;
  }
  const json& Member(const char* key) const { return Member(object_, key, key); }
  bool Has(const char* key) const { return object_.contains(key); }

  double Number(const json& v, const std::string& field) const {
    // NaN and infinities are written as null: refused here.
    if (!v.is_number()) Fail(field, "must be a finite number, not " + Shown(v));
    const double x = v.get<double>();
    if (!std::isfinite(x)) Fail(field, "must be a finite number");
    return x;
  }
  double Number(const char* key) const { return Number(Member(key), key); }

  std::int64_t Integer(const json& v, const std::string& field, std::int64_t min,
                       std::int64_t max) const {
    if (!v.is_number_integer()) Fail(field, "must be an integer, not " + Shown(v));
    if (v.is_number_unsigned() &&
        v.get<std::uint64_t>() >
            static_cast<std::uint64_t>(std::numeric_limits<std::int64_t>::max())) {
      Fail(field, "= " + Shown(v) + ": must be at most " + std::to_string(max));
    }
    const auto x = v.get<std::int64_t>();
    if (x < min || x > max) {
      Fail(field, "= " + std::to_string(x) + ": must be in " + std::to_string(min) + ".." +
                      std::to_string(max));
    }
    return x;
  }
  std::int64_t Integer(const char* key, std::int64_t min, std::int64_t max) const {
    return Integer(Member(key), key, min, max);
  }

  std::string String(const json& v, const std::string& field) const {
    if (!v.is_string()) Fail(field, "must be a string, not " + Shown(v));
    return v.get<std::string>();
  }
  std::string String(const char* key) const { return String(Member(key), key); }

  bool Bool(const char* key) const {
    const json& v = Member(key);
    if (!v.is_boolean()) Fail(key, "must be true or false, not " + Shown(v));
    return v.get<bool>();
  }

  // {"name": N, "slots": [[d, alpha, z], ...]}: one slot per agent, each finite.
  Formation FormationOf(const char* key, int agents) const {
    const json& f = Member(key);
    if (!f.is_object()) Fail(key, "must be an object {name, slots}, not " + Shown(f));
    Formation out;
    out.name = String(Member(f, std::string(key) + ".name", "name"), std::string(key) + ".name");
    if (out.name.empty() || out.name.size() > kMaxFormationName) {
      Fail(std::string(key) + ".name",
           "must have 1.." + std::to_string(kMaxFormationName) + " characters");
    }
    const std::string slots_field = std::string(key) + ".slots";
    const json& slots = Member(f, slots_field, "slots");
    if (!slots.is_array()) Fail(slots_field, "must be a list of [d, alpha, z]");
    if (static_cast<int>(slots.size()) != agents) {
      Fail(slots_field, "has " + std::to_string(slots.size()) +
                            " slots: must have one per agent (" + std::to_string(agents) + ")");
    }
    for (std::size_t i = 0; i < slots.size(); ++i) {
      const std::string field = slots_field + "[" + std::to_string(i) + "]";
      const json& s = slots[i];
      if (!s.is_array() || s.size() != 3) Fail(field, "must be [d, alpha, z], not " + Shown(s));
      Slot slot;
      slot.d = Number(s[0], field + "[0]");
      slot.alpha = Number(s[1], field + "[1]");
      slot.z = Number(s[2], field + "[2]");
      if (slot.d < 0.0) Fail(field + "[0]", "= " + Shown(s[0]) + ": d must be >= 0");
      out.slots.push_back(slot);
    }
    return out;
  }

  std::vector<bool> Members(const char* key, int agents) const {
    const std::string text = String(key);
    if (static_cast<int>(text.size()) != agents ||
        text.find_first_not_of("01") != std::string::npos) {
      Fail(key, "= \"" + (text.size() > 40 ? text.substr(0, 37) + "..." : text) +
                    "\": must be one 0 or 1 per agent (" + std::to_string(agents) + ")");
    }
    std::vector<bool> members(text.size());
    for (std::size_t i = 0; i < text.size(); ++i) members[i] = text[i] == '1';
    return members;
  }

  ClientRequest Client(const char* key) const {
    const json& v = Member(key);
    if (!v.is_array() || v.size() != 2) Fail(key, "must be [client_id, request_id]");
    ClientRequest r;
    r.client = static_cast<std::uint32_t>(
        Integer(v[0], std::string(key) + "[0]", 0, std::numeric_limits<std::uint32_t>::max()));
    r.request = static_cast<std::uint64_t>(
        Integer(v[1], std::string(key) + "[1]", 0, std::numeric_limits<std::int64_t>::max()));
    return r;
  }

 private:
  std::string where_;
  const json& object_;
};

// One line of text; a string that is not UTF-8 (a formation name, the leader's reason)
// is written with replacement characters rather than refused.
std::string Dump(const json& j) { return j.dump(-1, ' ', false, json::error_handler_t::replace); }

json FormationJson(const Formation& f) {
  json slots = json::array();
  for (const Slot& s : f.slots) slots.push_back({s.d, s.alpha, s.z});
  return {{"name", f.name}, {"slots", slots}};
}

std::string MembersText(const std::vector<bool>& members) {
  std::string text(members.size(), '0');
  for (std::size_t i = 0; i < members.size(); ++i) {
    if (members[i]) text[i] = '1';
  }
  return text;
}

std::optional<EpochSource> EpochSourceFromName(const std::string& name) {
  for (EpochSource s : {EpochSource::kCli, EpochSource::kSchedule, EpochSource::kReplan}) {
    if (name == EpochSourceName(s)) return s;
  }
  return std::nullopt;
}

std::optional<MemberState> MemberStateFromName(const std::string& name) {
  for (MemberState s : {MemberState::kMember, MemberState::kLeaving, MemberState::kLost}) {
    if (name == MemberStateName(s)) return s;
  }
  return std::nullopt;
}

// Applies one line (a JSON object) to the journal read so far.
void Apply(CoordinatorJournal& j, const LineReader& r, const std::string& kind) {
  const int n = j.run.agents;
  if (kind == "epoch") {
    JournalEpoch e;
    const std::uint32_t expected = j.LastAccepted() + 1;
    e.epoch = static_cast<std::uint32_t>(
        r.Integer("epoch", 1, std::numeric_limits<std::uint32_t>::max()));
    if (j.pending) {
      r.Fail("epoch", "= " + std::to_string(e.epoch) + ": epoch " + std::to_string(*j.pending) +
                          " still awaits the leader's answer (one reshape at a time)");
    }
    if (e.epoch != expected) {
      r.Fail("epoch", "= " + std::to_string(e.epoch) + ": must be " + std::to_string(expected) +
                          " (one after the last epoch the leader accepted)");
    }
    const std::string source = r.String("source");
    const auto s = EpochSourceFromName(source);
    if (!s) r.Fail("source", "= " + source + ": must be cli, schedule or replan");
    e.source = *s;
    e.design = r.FormationOf("design", n);
    e.formation = r.FormationOf("formation", n);
    e.members = r.Members("members", n);
    if (r.Has("client")) e.client = r.Client("client");
    if (e.source == EpochSource::kSchedule) ++j.scheduled;
    j.epochs[e.epoch] = e;
    j.pending = e.epoch;
  } else if (kind == "leader_answer") {
    const auto epoch = static_cast<std::uint32_t>(
        r.Integer("epoch", 1, std::numeric_limits<std::uint32_t>::max()));
    if (!j.pending || *j.pending != epoch) {
      r.Fail("epoch", "= " + std::to_string(epoch) + ": no answer awaited for it" +
                          (j.pending ? " (epoch " + std::to_string(*j.pending) + " is pending)"
                                     : " (none is pending)"));
    }
    const bool accepted = r.Bool("accepted");
    if (r.Has("reason")) r.String("reason");
    if (!accepted && !j.in_force.empty() && j.in_force.back().first == epoch) {
      r.Fail("accepted", "= false: epoch " + std::to_string(epoch) +
                             " is in force in the recording (the leader took it)");
    }
    if (!accepted) j.epochs.erase(epoch);
    j.pending.reset();
  } else if (kind == "in_force") {
    const auto epoch = static_cast<std::uint32_t>(
        r.Integer("epoch", 0, std::numeric_limits<std::uint32_t>::max()));
    const double t = r.Number("t");
    if (epoch != 0 && j.epochs.count(epoch) == 0) {
      r.Fail("epoch", "= " + std::to_string(epoch) + ": no such epoch was published");
    }
    if (!j.in_force.empty() && epoch <= j.in_force.back().first) {
      r.Fail("epoch", "= " + std::to_string(epoch) + ": must follow epoch " +
                          std::to_string(j.in_force.back().first) + " in force before");
    }
    if (!j.in_force.empty() && t < j.in_force.back().second) {
      r.Fail("t", "= " + LineReader::Shown(r.Member("t")) + ": must not be before " +
                      LineReader::Shown(json(j.in_force.back().second)) + " (the change before)");
    }
    j.in_force.emplace_back(epoch, t);
  } else if (kind == "member") {
    const auto agent = r.Integer("agent", 1, n);
    const std::string state = r.String("state");
    const auto s = MemberStateFromName(state);
    if (!s) r.Fail("state", "= " + state + ": must be member, leaving or lost");
    j.members[static_cast<std::size_t>(agent - 1)] = *s;
  } else if (kind == "cli_answer") {
    JournalCliAnswer a;
    a.request = r.Client("client");
    a.accepted = r.Bool("accepted");
    a.reason = r.Has("reason") ? r.String("reason") : "";
    a.payload = r.Has("payload") ? r.String("payload") : "";
    j.cli_answers.push_back(a);
  } else if (kind == "clock") {
    j.run_start_ns = r.Integer("run_start_ns", std::numeric_limits<std::int64_t>::min(),
                               std::numeric_limits<std::int64_t>::max());
  } else if (kind == "recording") {
    JournalRecordingCounts c;
    const std::int64_t most = std::numeric_limits<long>::max();
    c.late_agent_samples = static_cast<long>(r.Integer("late_agent_samples", 0, most));
    c.late_leader_samples = static_cast<long>(r.Integer("late_leader_samples", 0, most));
    c.missing_agent_steps = static_cast<long>(r.Integer("missing_agent_steps", 0, most));
    c.max_lag_s = r.Number("max_lag_s");
    if (c.max_lag_s < 0.0) r.Fail("max_lag_s", "must be >= 0");
    j.recording.back() = c;
  } else if (kind == "restart") {
    const json& start = r.Member("gap_start");
    std::optional<double> gap_start;
    if (!start.is_null()) gap_start = r.Number(start, "gap_start");
    j.mcap_files.push_back(r.String("mcap"));
    // A resumed coordinator lost before it wrote anything leaves its gap open: its
    // successor's gap is the same one, from the same start.
    if (j.gaps.empty() || j.gaps.back().end) j.gaps.push_back(JournalGap{gap_start, {}});
    j.recording.emplace_back();
  } else if (kind == "gap_end") {
    const double t = r.Number("t");
    if (j.gaps.empty() || j.gaps.back().end) {
      r.Fail("kind", "= gap_end: no gap is open (it follows a restart line)");
    }
    if (j.gaps.back().start && t < *j.gaps.back().start) {
      r.Fail("t", "= " + LineReader::Shown(r.Member("t")) +
                      ": must not be before the gap's start " +
                      LineReader::Shown(json(*j.gaps.back().start)));
    }
    j.gaps.back().end = t;
  } else {
    r.Fail("kind", "= " + kind +
                       ": must be one of journal (first line only), epoch, leader_answer, "
                       "in_force, member, cli_answer, clock, recording, restart, gap_end");
  }
}

}  // namespace

const char* EpochSourceName(EpochSource s) {
  switch (s) {
    case EpochSource::kCli:
      return "cli";
    case EpochSource::kSchedule:
      return "schedule";
    case EpochSource::kReplan:
      return "replan";
  }
  return "?";
}

std::uint32_t CoordinatorJournal::LastAccepted() const {
  for (auto it = epochs.rbegin(); it != epochs.rend(); ++it) {
    if (!pending || it->first != *pending) return it->first;
  }
  return 0;
}

std::uint32_t CoordinatorJournal::NextEpoch() const {
  return pending ? *pending + 1 : LastAccepted() + 1;
}

CoordinatorJournal ParseJournal(const std::string& text, const std::string& file) {
  CoordinatorJournal j;
  const std::size_t whole = text.rfind('\n') == std::string::npos ? 0 : text.rfind('\n') + 1;
  j.whole_bytes = whole;
  j.dropped_partial_line = whole < text.size();
  std::size_t begin = 0;
  std::size_t line = 0;
  while (begin < whole) {
    const std::size_t end = text.find('\n', begin);
    ++line;
    const std::string where = file + ":" + std::to_string(line);
    json object;
    try {
      object = json::parse(text.begin() + static_cast<std::ptrdiff_t>(begin),
                           text.begin() + static_cast<std::ptrdiff_t>(end));
    } catch (const json::parse_error& e) {
      std::string what = e.what();
      // "[json.exception.parse_error.101] parse error at line 1, column 5: ..." -> the rule.
      const std::size_t colon = what.find(": ");
      throw JournalError(where + ": not a JSON object (" +
                         (colon == std::string::npos ? what : what.substr(colon + 2)) + ")");
    }
    begin = end + 1;
    if (!object.is_object()) throw JournalError(where + ": must be a JSON object");
    const LineReader r(file, line, object);
    const std::string kind = r.String("kind");
    if (line == 1) {
      if (kind != "journal") {
        r.Fail("kind", "= " + kind + ": the first line must be the journal's (kind journal)");
      }
      const std::string format = r.String("format");
      if (format != kFormat) r.Fail("format", "= " + format + ": must be \"" + kFormat + "\"");
      const auto version = r.Integer("version", 0, std::numeric_limits<std::int32_t>::max());
      if (version != kVersion) {
        r.Fail("version", "= " + std::to_string(version) + ": this coordinator reads version " +
                              std::to_string(kVersion));
      }
      j.run.scenario = r.String("scenario");
      j.run.agents = static_cast<int>(r.Integer("agents", 1, 1'000'000));
      j.run.clock = r.String("clock");
      if (j.run.clock != "realtime" && j.run.clock != "lockstep") {
        r.Fail("clock", "= " + j.run.clock + ": must be realtime or lockstep");
      }
      j.run.dt = r.Number("dt");
      if (!(j.run.dt > 0.0)) r.Fail("dt", "must be > 0");
      j.members.assign(static_cast<std::size_t>(j.run.agents), MemberState::kMember);
      j.recording.emplace_back();
      continue;
    }
    if (kind == "journal") r.Fail("kind", "= journal: only the first line is the journal's");
    Apply(j, r, kind);
  }
  if (line == 0) throw JournalError(file + ": empty (no journal line)");
  return j;
}

CoordinatorJournal ReadJournal(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw JournalError(path + ": cannot read: " + std::strerror(errno));
  std::ostringstream text;
  text << in.rdbuf();
  return ParseJournal(text.str(), path);
}

std::optional<std::string> JournalRunMismatch(const CoordinatorJournal& journal,
                                              const JournalRun& run) {
  const JournalRun& j = journal.run;
  if (j.scenario != run.scenario) {
    return "scenario = " + j.scenario + ": this run's is " + run.scenario;
  }
  if (j.agents != run.agents) {
    return "agents = " + std::to_string(j.agents) + ": this run has " + std::to_string(run.agents);
  }
  if (j.clock != run.clock) return "clock = " + j.clock + ": this run's is " + run.clock;
  // The same rate gives the same double (1 / rate).
  if (j.dt != run.dt) {
    return "dt = " + json(j.dt).dump() + ": this run's tick is " + json(run.dt).dump() +
           " s (another --rate)";
  }
  return std::nullopt;
}

std::vector<std::uint32_t> LastSlotEpochs(
    const std::map<std::uint32_t, std::vector<bool>>& members_by_epoch, int agent_count) {
  std::vector<std::uint32_t> last(static_cast<std::size_t>(std::max(agent_count, 0)), 0);
  for (const auto& [epoch, members] : members_by_epoch) {
    for (std::size_t i = 0; i < last.size() && i < members.size(); ++i) {
      if (members[i]) last[i] = epoch;
    }
  }
  return last;
}

// ---- the writer ----

JournalWriter JournalWriter::Create(const std::string& path, const JournalRun& run) {
  const int fd = ::open(path.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_APPEND | O_CLOEXEC, 0644);
  if (fd < 0) throw std::runtime_error(path + ": cannot open for writing: " + std::strerror(errno));
  JournalWriter w(path, fd);
  w.Line(Dump(json{{"kind", "journal"},
                   {"format", kFormat},
                   {"version", kVersion},
                   {"scenario", run.scenario},
                   {"agents", run.agents},
                   {"clock", run.clock},
                   {"dt", run.dt}}));
  return w;
}

JournalWriter JournalWriter::Continue(const std::string& path, std::size_t whole_bytes) {
  const int fd = ::open(path.c_str(), O_WRONLY | O_APPEND | O_CLOEXEC);
  if (fd < 0) throw std::runtime_error(path + ": cannot open for writing: " + std::strerror(errno));
  // A line the kill cut is no record: it goes before anything is appended.
  if (::ftruncate(fd, static_cast<off_t>(whole_bytes)) != 0) {
    const int error = errno;
    ::close(fd);
    throw std::runtime_error(path + ": cannot cut its last line: " + std::strerror(error));
  }
  return JournalWriter(path, fd);
}

JournalWriter::JournalWriter(JournalWriter&& other) noexcept
    : path_(std::move(other.path_)), fd_(std::exchange(other.fd_, -1)) {}

JournalWriter& JournalWriter::operator=(JournalWriter&& other) noexcept {
  if (this != &other) {
    if (fd_ >= 0) ::close(fd_);
    path_ = std::move(other.path_);
    fd_ = std::exchange(other.fd_, -1);
  }
  return *this;
}

JournalWriter::~JournalWriter() {
  if (fd_ >= 0) ::close(fd_);
}

void JournalWriter::Line(const std::string& json_object) {
  // One write(2) of the whole line (O_APPEND): the kernel gets the record whole or, if
  // the process is killed while the kernel copies a line longer than a page, cut at a
  // page boundary, which the reader drops as a line without its newline.
  const std::string line = json_object + "\n";
  std::size_t done = 0;
  while (done < line.size()) {
    const ssize_t n = ::write(fd_, line.data() + done, line.size() - done);
    if (n < 0) {
      if (errno == EINTR) continue;
      throw std::runtime_error(path_ + ": write failed: " + std::strerror(errno));
    }
    done += static_cast<std::size_t>(n);
  }
}

void JournalWriter::Epoch(const JournalEpoch& e) {
  json j = {{"kind", "epoch"},
            {"epoch", e.epoch},
            {"source", EpochSourceName(e.source)},
            {"design", FormationJson(e.design)},
            {"formation", FormationJson(e.formation)},
            {"members", MembersText(e.members)}};
  if (e.client) j["client"] = {e.client->client, e.client->request};
  Line(Dump(j));
}

void JournalWriter::LeaderAnswer(std::uint32_t epoch, bool accepted, const std::string& reason) {
  json j = {{"kind", "leader_answer"}, {"epoch", epoch}, {"accepted", accepted}};
  if (!reason.empty()) j["reason"] = reason;
  Line(Dump(j));
}

void JournalWriter::InForce(std::uint32_t epoch, double t) {
  Line(Dump(json{{"kind", "in_force"}, {"epoch", epoch}, {"t", t}}));
}

void JournalWriter::Member(int agent, MemberState state) {
  Line(Dump(json{{"kind", "member"}, {"agent", agent}, {"state", MemberStateName(state)}}));
}

void JournalWriter::CliAnswer(const JournalCliAnswer& a) {
  json j = {{"kind", "cli_answer"},
            {"client", {a.request.client, a.request.request}},
            {"accepted", a.accepted}};
  if (!a.reason.empty()) j["reason"] = a.reason;
  if (!a.payload.empty()) j["payload"] = a.payload;
  Line(Dump(j));
}

void JournalWriter::Clock(std::int64_t run_start_ns) {
  Line(Dump(json{{"kind", "clock"}, {"run_start_ns", run_start_ns}}));
}

void JournalWriter::Recording(const JournalRecordingCounts& c) {
  Line(Dump(json{{"kind", "recording"},
                 {"late_agent_samples", c.late_agent_samples},
                 {"late_leader_samples", c.late_leader_samples},
                 {"missing_agent_steps", c.missing_agent_steps},
                 {"max_lag_s", c.max_lag_s}}));
}

void JournalWriter::Restart(std::optional<double> gap_start, const std::string& mcap_file) {
  Line(Dump(json{{"kind", "restart"},
                 {"gap_start", gap_start ? json(*gap_start) : json(nullptr)},
                 {"mcap", mcap_file}}));
}

void JournalWriter::GapEnd(double t) { Line(Dump(json{{"kind", "gap_end"}, {"t", t}})); }

}  // namespace swarm
