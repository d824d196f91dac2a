#include "leader/checkpoint/leader_checkpoint.h"

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <limits>
#include <nlohmann/json.hpp>
#include <sstream>

namespace swarm {
namespace {

using nlohmann::json;

constexpr const char* kFormat = "swarm-leader checkpoint";
constexpr int kVersion = 1;

const char* FrameModeName(FrameMode mode) {
  switch (mode) {
    case FrameMode::kFollowPath:
      return "follow_path";
    case FrameMode::kRate:
      return "rate";
    case FrameMode::kVl2Speed:
      return "vl2_speed";
  }
  return "?";
}

json SinusoidJson(const Sinusoid& s) {
  return {{"offset", s.offset},
          {"amplitude", s.amplitude},
          {"frequency", s.frequency},
          {"phase", s.phase}};
}

// Reads fields of one JSON document, each named by its dotted path in every message.
class FieldReader {
 public:
  explicit FieldReader(std::string file) : file_(std::move(file)) {}

  [[noreturn]] void Fail(const std::string& field, const std::string& rule) const {
    throw CheckpointError(file_ + ": " + field + ": " + rule);
  }

  const json& Member(const json& object, const std::string& path, const char* key) const {
    const std::string field = Join(path, key);
    if (!object.is_object()) Fail(path.empty() ? "(top level)" : path, "must be an object");
    const auto it = object.find(key);
    if (it == object.end()) Fail(field, "missing");
    return *it;
  }

  double Number(const json& object, const std::string& path, const char* key) const {
    const json& v = Member(object, path, key);
    // A NaN or an infinity is written as null by the JSON writer: refused here.
    if (!v.is_number()) Fail(Join(path, key), "must be a finite number, not " + Shown(v));
    const double x = v.get<double>();
    if (!std::isfinite(x)) Fail(Join(path, key), "must be a finite number");
    return x;
  }

  std::int64_t Integer(const json& object, const std::string& path, const char* key,
                       std::int64_t min, std::int64_t max) const {
    const json& v = Member(object, path, key);
    if (!v.is_number_integer()) Fail(Join(path, key), "must be an integer, not " + Shown(v));
    if (v.is_number_unsigned() &&
        v.get<std::uint64_t>() >
            static_cast<std::uint64_t>(std::numeric_limits<std::int64_t>::max())) {
      Fail(Join(path, key), "must be at most " + std::to_string(max));
    }
    const auto x = v.get<std::int64_t>();
    if (x < min || x > max) {
      Fail(Join(path, key), "= " + std::to_string(x) + ": must be in " + std::to_string(min) +
                                ".." + std::to_string(max));
    }
    return x;
  }

  std::string String(const json& object, const std::string& path, const char* key) const {
    const json& v = Member(object, path, key);
    if (!v.is_string()) Fail(Join(path, key), "must be a string, not " + Shown(v));
    return v.get<std::string>();
  }

  Sinusoid ReadSinusoid(const json& object, const std::string& path, const char* key) const {
    const json& v = Member(object, path, key);
    const std::string p = Join(path, key);
    return {Number(v, p, "offset"), Number(v, p, "amplitude"), Number(v, p, "frequency"),
            Number(v, p, "phase")};
  }

  static std::string Join(const std::string& path, const char* key) {
    return path.empty() ? std::string(key) : path + "." + key;
  }

  static std::string Shown(const json& v) {
    std::string text = v.dump();
    if (text.size() > 40) text = text.substr(0, 37) + "...";
    return text;
  }

 private:
  std::string file_;
};

constexpr std::int64_t kMaxTick = std::int64_t{1} << 53;  // ticks stay exact as doubles
constexpr std::int64_t kMaxEpoch = std::numeric_limits<std::uint32_t>::max();

}  // namespace

std::string CheckpointToJson(const LeaderCheckpoint& c) {
  const VirtualStructureParams& p = c.structure.params;
  const VirtualStructureState& s = c.structure.state;
  json pending = json::array();
  for (const auto& [tick, epoch] : c.epochs.pending) {
    pending.push_back({{"tick", tick}, {"epoch", epoch}});
  }
  json j = {
      {"format", kFormat},
      {"version", kVersion},
      {"clock", c.clock},
      {"dt", c.dt},
      {"agents", c.agent_count},
      {"tick", c.tick},
      {"t", c.t},
      {"structure",
       {{"params",
         {{"vl2_distance", p.vl2_distance},
          {"path_rate", SinusoidJson(p.path_rate)},
          {"speed_rate", SinusoidJson(p.speed_rate)},
          {"frame_mode", FrameModeName(p.frame_mode)},
          {"frame_rate", SinusoidJson(p.frame_rate)},
          {"vl2_speed", p.vl2_speed},
          {"climb_rate", SinusoidJson(p.climb_rate)}}},
        {"state",
         {{"t", s.t},
          {"x", s.position.x()},
          {"y", s.position.y()},
          {"path_heading", s.path_heading},
          {"speed", s.speed},
          {"frame_angle", s.frame_angle},
          {"altitude", s.altitude}}},
        {"profile_origin", c.structure.profile_origin},
        {"climb_origin", c.structure.climb_origin}}},
      {"epochs",
       {{"in_force", c.epochs.in_force},
        {"last_requested", c.epochs.last_requested},
        {"last_switch_tick", c.epochs.last_switch_tick},
        {"pending", pending},
        {"holds", c.epochs.holds}}},
      {"guide", nullptr},
  };
  if (c.guide) {
    j["guide"] = {
        {"speed", c.guide->speed}, {"omega", c.guide->omega}, {"after_tick", c.guide->after_tick}};
  }
  return j.dump(1) + "\n";
}

LeaderCheckpoint CheckpointFromJson(const std::string& text, const std::string& file) {
  const FieldReader r(file);
  json j;
  try {
    j = json::parse(text);
  } catch (const json::parse_error& e) {
    throw CheckpointError(file +
                          ": not a complete JSON document (truncated or corrupt): " + e.what());
  }
  if (!j.is_object()) r.Fail("(top level)", "must be an object");
  if (r.String(j, "", "format") != kFormat)
    r.Fail("format", std::string("must be \"") + kFormat + "\"");
  if (const auto v = r.Integer(j, "", "version", 0, 1000); v != kVersion) {
    r.Fail("version",
           "= " + std::to_string(v) + ": this leader reads version " + std::to_string(kVersion));
  }
  LeaderCheckpoint c;
  c.clock = r.String(j, "", "clock");
  if (c.clock != "realtime" && c.clock != "lockstep") {
    r.Fail("clock", "= \"" + c.clock + "\": must be \"realtime\" or \"lockstep\"");
  }
  c.dt = r.Number(j, "", "dt");
  if (!(c.dt > 0.0)) r.Fail("dt", "must be > 0");
  c.agent_count = static_cast<std::size_t>(r.Integer(j, "", "agents", 1, 1'000'000));
  c.tick = r.Integer(j, "", "tick", 0, kMaxTick);
  c.t = r.Number(j, "", "t");
  // t is tick * dt, computed the way shell::RunTiming::TimeOf does.
  if (c.t != static_cast<double>(c.tick) * c.dt) {
    r.Fail("t", "= " + FieldReader::Shown(j["t"]) + ": must be tick * dt (" +
                    std::to_string(static_cast<double>(c.tick) * c.dt) + ")");
  }

  const json& st = r.Member(j, "", "structure");
  const json& pj = r.Member(st, "structure", "params");
  VirtualStructureParams& p = c.structure.params;
  p.vl2_distance = r.Number(pj, "structure.params", "vl2_distance");
  p.path_rate = r.ReadSinusoid(pj, "structure.params", "path_rate");
  p.speed_rate = r.ReadSinusoid(pj, "structure.params", "speed_rate");
  const std::string mode = r.String(pj, "structure.params", "frame_mode");
  if (mode == "follow_path") {
    p.frame_mode = FrameMode::kFollowPath;
  } else if (mode == "rate") {
    p.frame_mode = FrameMode::kRate;
  } else if (mode == "vl2_speed") {
    p.frame_mode = FrameMode::kVl2Speed;
  } else {
    r.Fail("structure.params.frame_mode",
           "= \"" + mode + "\": must be \"follow_path\", \"rate\" or \"vl2_speed\"");
  }
  p.frame_rate = r.ReadSinusoid(pj, "structure.params", "frame_rate");
  p.vl2_speed = r.Number(pj, "structure.params", "vl2_speed");
  p.climb_rate = r.ReadSinusoid(pj, "structure.params", "climb_rate");
  const json& sj = r.Member(st, "structure", "state");
  VirtualStructureState& s = c.structure.state;
  s.t = r.Number(sj, "structure.state", "t");
  s.position = {r.Number(sj, "structure.state", "x"), r.Number(sj, "structure.state", "y")};
  s.path_heading = r.Number(sj, "structure.state", "path_heading");
  s.speed = r.Number(sj, "structure.state", "speed");
  s.frame_angle = r.Number(sj, "structure.state", "frame_angle");
  s.altitude = r.Number(sj, "structure.state", "altitude");
  c.structure.profile_origin = r.Number(st, "structure", "profile_origin");
  c.structure.climb_origin = r.Number(st, "structure", "climb_origin");
  // The structure integrates its own time (t += dt per step): it agrees with tick * dt to
  // rounding, and a structure of another instant is refused.
  if (std::abs(s.t - c.t) > 1e-6 * std::max(1.0, c.t)) {
    r.Fail("structure.state.t", "= " + FieldReader::Shown(sj["t"]) + ": must equal t (" +
                                    FieldReader::Shown(j["t"]) + ") to rounding");
  }
  try {
    VirtualStructure check(c.structure);
  } catch (const std::invalid_argument& e) {
    r.Fail("structure", e.what());
  }

  const json& ej = r.Member(j, "", "epochs");
  EpochScheduleState& e = c.epochs;
  e.in_force = static_cast<std::uint32_t>(r.Integer(ej, "epochs", "in_force", 0, kMaxEpoch));
  e.last_requested =
      static_cast<std::uint32_t>(r.Integer(ej, "epochs", "last_requested", 0, kMaxEpoch));
  e.last_switch_tick = r.Integer(ej, "epochs", "last_switch_tick", -1, kMaxTick);
  const json& pending = r.Member(ej, "epochs", "pending");
  if (!pending.is_array()) r.Fail("epochs.pending", "must be an array");
  for (std::size_t i = 0; i < pending.size(); ++i) {
    const std::string at = "epochs.pending[" + std::to_string(i) + "]";
    const std::int64_t tick = r.Integer(pending[i], at, "tick", 0, kMaxTick);
    const auto epoch = static_cast<std::uint32_t>(r.Integer(pending[i], at, "epoch", 1, kMaxEpoch));
    // Switches up to the saved tick's own are applied when a tick goes out, and the state
    // of tick k is saved before k goes out: a switch at k may still be pending.
    if (tick < c.tick) {
      r.Fail(at + ".tick", "= " + std::to_string(tick) + ": must not be before tick");
    }
    if (!e.pending.emplace(tick, epoch).second) r.Fail(at + ".tick", "appears twice");
  }
  const json& holds = r.Member(ej, "epochs", "holds");
  if (!holds.is_array()) r.Fail("epochs.holds", "must be an array");
  for (std::size_t i = 0; i < holds.size(); ++i) {
    if (!holds[i].is_number_integer() || holds[i].get<std::int64_t>() < 0) {
      r.Fail("epochs.holds[" + std::to_string(i) + "]", "must be an integer >= 0");
    }
    e.holds.push_back(holds[i].get<std::int64_t>());
  }
  if (auto why = EpochSchedule::WhyInvalid(e)) r.Fail("epochs", *why);

  const json& g = r.Member(j, "", "guide");
  if (!g.is_null()) {
    GuideCommand guide;
    guide.speed = r.Number(g, "guide", "speed");
    guide.omega = r.Number(g, "guide", "omega");
    guide.after_tick = r.Integer(g, "guide", "after_tick", -1, kMaxTick);
    if (guide.after_tick >= c.tick) r.Fail("guide.after_tick", "must be before tick");
    c.guide = guide;
  }
  return c;
}

void WriteCheckpoint(const std::string& path, const LeaderCheckpoint& checkpoint) {
  const std::string text = CheckpointToJson(checkpoint);
  const std::string tmp = path + ".tmp";
  std::FILE* f = std::fopen(tmp.c_str(), "wb");
  if (!f) throw std::runtime_error(tmp + ": cannot write: " + std::strerror(errno));
  const bool written = std::fwrite(text.data(), 1, text.size(), f) == text.size();
  const int saved_errno = errno;
  // Closed before the rename: a process killed after the rename leaves a whole file (a
  // crash of the machine may not: no fsync, the checkpoint outlives processes, not power).
  if (std::fclose(f) != 0 || !written) {
    throw std::runtime_error(tmp +
                             ": cannot write: " + std::strerror(written ? errno : saved_errno));
  }
  if (std::rename(tmp.c_str(), path.c_str()) != 0) {
    throw std::runtime_error(path + ": cannot rename " + tmp + " over it: " + std::strerror(errno));
  }
}

LeaderCheckpoint ReadCheckpoint(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw CheckpointError(path + ": cannot read: " + std::strerror(errno));
  std::ostringstream text;
  text << in.rdbuf();
  if (in.bad()) throw CheckpointError(path + ": cannot read");
  return CheckpointFromJson(text.str(), path);
}

}  // namespace swarm
