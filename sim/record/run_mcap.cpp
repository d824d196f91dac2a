#include "sim/record/run_mcap.h"

#include <Eigen/Geometry>
#include <algorithm>
#include <charconv>
#include <cmath>
#include <nlohmann/json.hpp>
#include <string_view>
#include <system_error>
#include <tuple>

#include "agent/control/formation_controller.h"
#include "agent/control/formation_controller3d.h"
#include "agent/control/formation_errors.h"
#include "agent/control/virtual_leaders.h"
#include "sim/record/foxglove_schemas.h"

namespace swarm {
namespace {

// Ordered: the schemas list the fields in the order of agents.csv and of the messages.
using json = nlohmann::ordered_json;

struct Field {
  const char* name;
  const char* type;  ///< JSON schema type
  const char* description;
};

const std::vector<Field> kAgentFields2D = {
    {"t", "number", "run time, s"},
    {"agent", "integer", "agent id, 1-based"},
    {"epoch", "integer", "formation epoch whose slot the law tracked"},
    {"x", "number", "position, m, frame world"},
    {"y", "number", "position, m"},
    {"theta", "number", "heading, rad"},
    {"v", "number", "speed, m/s"},
    {"omega", "number", "turn rate input, rad/s"},
    {"u", "number", "acceleration input, m/s^2"},
    {"e_l", "number", "distance error (eq. 2.4), m^2"},
    {"e_theta", "number", "angle error (eq. 2.4), rad"},
    {"pos_err", "number", "distance to the slot, m"},
    {"mode", "string", "controller mode (agents.csv mode without +sat)"},
    {"saturated", "boolean", "the input limits clipped the law's output"},
    {"detected", "boolean", "surveillance runs: the target lay in the sensor footprint"},
};

const std::vector<Field> kAgentFields3D = {
    {"t", "number", "run time, s"},
    {"agent", "integer", "agent id, 1-based"},
    {"epoch", "integer", "formation epoch whose slot the law tracked"},
    {"x", "number", "position, m, frame world"},
    {"y", "number", "position, m"},
    {"z", "number", "position, m (up)"},
    {"theta", "number", "heading, rad"},
    {"phi", "number", "climb angle, rad"},
    {"v", "number", "speed, m/s"},
    {"omega", "number", "turn rate input, rad/s"},
    {"tau", "number", "climb angle rate input, rad/s"},
    {"u", "number", "acceleration input, m/s^2"},
    {"ex", "number", "formation error E = r - r*, m"},
    {"ey", "number", "formation error, m"},
    {"ez", "number", "formation error, m"},
    {"pos_err", "number", "|E|, m"},
    {"mode", "string", "controller mode (agents.csv mode without +sat)"},
    {"saturated", "boolean", "the input limits clipped the law's output"},
};

const std::vector<Field> kLeaderFields2D = {
    {"t", "number", "run time, s"},
    {"vl1_x", "number", "virtual leader 1, m"},
    {"vl1_y", "number", "virtual leader 1, m"},
    {"vl2_x", "number", "virtual leader 2, m"},
    {"vl2_y", "number", "virtual leader 2, m"},
    {"frame_angle", "number", "Theta_B, rad"},
    {"path_heading", "number", "psi, rad"},
    {"speed", "number", "v_VS, m/s"},
};

const std::vector<Field> kLeaderFields3D = {
    {"t", "number", "run time, s"},
    {"vl1_x", "number", "virtual leader 1, m"},
    {"vl1_y", "number", "virtual leader 1, m"},
    {"vl1_z", "number", "virtual leader 1, m (the VS altitude)"},
    {"vl2_x", "number", "virtual leader 2, m"},
    {"vl2_y", "number", "virtual leader 2, m"},
    {"vl2_z", "number", "virtual leader 2, m (the VS altitude)"},
    {"frame_angle", "number", "Theta_B, rad"},
    {"path_heading", "number", "psi, rad"},
    {"speed", "number", "v_VS, m/s"},
};

std::string JsonSchema(const std::string& title, const std::string& description,
                       const std::vector<Field>& fields) {
  json properties = json::object();
  json required = json::array();
  for (const Field& f : fields) {
    properties[f.name] = {{"type", f.type}, {"description", f.description}};
    required.push_back(f.name);
  }
  return json{{"title", title},
              {"description", description},
              {"type", "object"},
              {"properties", properties},
              {"required", required}}
      .dump();
}

std::uint64_t Nanoseconds(double t) {
  // Run time starts at 0; anything else (never expected) is clamped rather than wrapped.
  return std::isfinite(t) && t > 0.0 ? static_cast<std::uint64_t>(std::llround(t * 1e9)) : 0;
}

/// One JSON object written straight into a string: every row of a run goes through
/// here, and a DOM (nlohmann) per row cost four times the simulation itself.
class JsonObject {
 public:
  explicit JsonObject(std::string& out) : out_(out) { out_ += '{'; }
  ~JsonObject() { out_ += '}'; }
  JsonObject(const JsonObject&) = delete;
  JsonObject& operator=(const JsonObject&) = delete;

  /// The shortest text that reads back as the same double; null for NaN and infinities
  /// (JSON has no such numbers).
  JsonObject& Number(const char* key, double v) {
    Key(key);
    AppendNumber(out_, v);
    return *this;
  }
  /// Fixed-point with 6 decimals (scene coordinates: the micrometre is far below what a
  /// panel shows, and keeps the messages short).
  JsonObject& Micrometres(const char* key, double v) {
    Key(key);
    char buf[64];
    const auto r = std::isfinite(v)
                       ? std::to_chars(buf, buf + sizeof buf, v, std::chars_format::fixed, 6)
                       : std::to_chars_result{buf, std::errc::invalid_argument};
    if (r.ec == std::errc()) {
      out_.append(buf, r.ptr);
    } else {
      AppendNumber(out_, v);  // null, or a value too large for fixed-point text
    }
    return *this;
  }
  JsonObject& Integer(const char* key, long long v) {
    Key(key);
    out_ += std::to_string(v);
    return *this;
  }
  JsonObject& Bool(const char* key, bool v) {
    Key(key);
    out_ += v ? "true" : "false";
    return *this;
  }
  /// Our strings (ids, mode names, "world") need no escapes but quotes and backslashes.
  JsonObject& String(const char* key, std::string_view v) {
    Key(key);
    out_ += '"';
    for (const char c : v) {
      if (c == '"' || c == '\\') out_ += '\\';
      out_ += c;
    }
    out_ += '"';
    return *this;
  }
  /// A value that is already JSON text.
  JsonObject& Raw(const char* key, std::string_view text) {
    Key(key);
    out_ += text;
    return *this;
  }
  /// The key of a nested value the caller writes next (an object or an array).
  std::string& Nested(const char* key) {
    Key(key);
    return out_;
  }

  static void AppendNumber(std::string& out, double v) {
    if (!std::isfinite(v)) {
      out += "null";
      return;
    }
    char buf[64];
    const auto r = std::to_chars(buf, buf + sizeof buf, v);
    out.append(buf, r.ptr);
  }

 private:
  void Key(const char* key) {
    if (!first_) out_ += ',';
    first_ = false;
    out_ += '"';
    out_ += key;
    out_ += "\":";
  }

  std::string& out_;
  bool first_ = true;
};

void AppendTime(std::string& out, std::uint64_t ns) {
  JsonObject(out)
      .Integer("sec", static_cast<long long>(ns / 1000000000ULL))
      .Integer("nsec", static_cast<long long>(ns % 1000000000ULL));
}

void AppendVector3(std::string& out, const Eigen::Vector3d& p) {
  JsonObject(out).Micrometres("x", p.x()).Micrometres("y", p.y()).Micrometres("z", p.z());
}

void AppendPose(std::string& out, const Eigen::Vector3d& position, const Eigen::Quaterniond& q) {
  JsonObject pose(out);
  AppendVector3(pose.Nested("position"), position);
  JsonObject(pose.Nested("orientation"))
      .Number("x", q.x())
      .Number("y", q.y())
      .Number("z", q.z())
      .Number("w", q.w());
}

struct Rgba {
  double r, g, b, a;
};

void AppendColor(std::string& out, const Rgba& c) {
  JsonObject(out).Number("r", c.r).Number("g", c.g).Number("b", c.b).Number("a", c.a);
}

void AppendSize(std::string& out, double edge) {
  JsonObject(out).Number("x", edge).Number("y", edge).Number("z", edge);
}

/// A foxglove.SceneEntity with every field the schema lists: `primitives` (e.g.
/// "arrows") holds `primitive_array` (JSON), the other primitive arrays are empty.
std::string Entity(std::uint64_t ns, const std::string& id,
                   const std::vector<std::pair<const char*, std::string>>& metadata,
                   const char* primitives, const std::string& primitive_array) {
  std::string out;
  out.reserve(256 + primitive_array.size());
  {
    JsonObject e(out);
    AppendTime(e.Nested("timestamp"), ns);
    e.String("frame_id", "world").String("id", id);
    AppendTime(e.Nested("lifetime"), 0);  // 0: until replaced
    e.Bool("frame_locked", false);
    std::string& m = e.Nested("metadata");
    m += '[';
    for (std::size_t i = 0; i < metadata.size(); ++i) {
      if (i > 0) m += ',';
      JsonObject(m).String("key", metadata[i].first).String("value", metadata[i].second);
    }
    m += ']';
    for (const char* kind :
         {"arrows", "cubes", "spheres", "cylinders", "lines", "triangles", "texts", "models"}) {
      e.Raw(kind, std::string_view(kind) == primitives ? primitive_array : "[]");
    }
  }
  return out;
}

/// Heading theta about z, then the climb angle phi (nose up: about -y).
Eigen::Quaterniond HeadingQuaternion(double theta, double phi) {
  return Eigen::Quaterniond(Eigen::AngleAxisd(theta, Eigen::Vector3d::UnitZ()) *
                            Eigen::AngleAxisd(-phi, Eigen::Vector3d::UnitY()));
}

std::string SceneUpdate(const std::vector<std::string>& entities) {
  std::string out = R"({"deletions":[],"entities":[)";
  for (std::size_t i = 0; i < entities.size(); ++i) {
    if (i > 0) out += ',';
    out += entities[i];
  }
  out += "]}";
  return out;
}

/// Markers at a tenth of the formation's largest slot distance (1 m without one).
double MarkerSize(const Formation& formation) {
  double d = 0.0;
  for (const Slot& s : formation.slots) d = std::max(d, std::abs(s.d));
  return d > 0.0 ? 0.1 * d : 1.0;
}

}  // namespace

RunMcap::RunMcap(const std::string& path, const Scenario& scenario)
    : three_d_(scenario.model == AgentModel::k3D),
      marker_size_(MarkerSize(scenario.formation)),
      writer_(path, "", "swarmform sim/record/mcap_writer"),
      agent_scene_index_(scenario.AgentCount(), -1) {
  // One schema per message type; a run's agents and leaders are all of its model.
  const char* agent_type = three_d_ ? "swarm.AgentState3D" : "swarm.AgentState";
  const char* leader_type = three_d_ ? "swarm.LeaderState3D" : "swarm.LeaderState";
  const std::uint16_t agent_schema =
      writer_.AddSchema(agent_type, "jsonschema",
                        JsonSchema(agent_type, "One agent at one recorded tick (an agents.csv row)",
                                   three_d_ ? kAgentFields3D : kAgentFields2D));
  const std::uint16_t leader_schema = writer_.AddSchema(
      leader_type, "jsonschema",
      JsonSchema(leader_type, "Both virtual leaders at one recorded tick (a leaders.csv row)",
                 three_d_ ? kLeaderFields3D : kLeaderFields2D));
  const std::uint16_t scene_schema =
      writer_.AddSchema("foxglove.SceneUpdate", "jsonschema", foxglove::kSceneUpdateJsonSchema);
  agents_channel_ = writer_.AddChannel(agent_schema, "/swarm/agents", "json");
  leaders_channel_ = writer_.AddChannel(leader_schema, "/swarm/leaders", "json");
  scene_agents_channel_ = writer_.AddChannel(scene_schema, "/scene/agents", "json");
  scene_slots_channel_ = writer_.AddChannel(scene_schema, "/scene/slots", "json");
  scene_leaders_channel_ = writer_.AddChannel(scene_schema, "/scene/leaders", "json");
}

void RunMcap::BeginFormation(const Formation& formation) { formation_ = formation; }

bool RunMcap::SceneDue(long& last_index, double t) const {
  // The scene period t falls in (a hair of slack so that t = k * period lands in k).
  const long index = std::isfinite(t) ? std::lround(std::floor(t / kScenePeriod + 1e-9)) : 0;
  if (last_index >= 0 && index <= last_index) return false;
  last_index = index;
  return true;
}

void RunMcap::RecordLeaders(double t, const LeaderSnapshot& s) {
  // The agents recorded before this leader row belong to the previous tick.
  FlushScene();
  leaders_ = s;
  const std::uint64_t ns = Nanoseconds(t);
  // Both leaders fly at the VS altitude (as in leaders.csv).
  const double z = three_d_ ? s.vertical.z : 0.0;
  std::string row;
  {
    JsonObject r(row);
    r.Number("t", t).Number("vl1_x", s.leaders.vl1.p.x()).Number("vl1_y", s.leaders.vl1.p.y());
    if (three_d_) r.Number("vl1_z", z);
    r.Number("vl2_x", s.leaders.vl2.p.x()).Number("vl2_y", s.leaders.vl2.p.y());
    if (three_d_) r.Number("vl2_z", z);
    r.Number("frame_angle", s.vs.frame_angle)
        .Number("path_heading", s.vs.path_heading)
        .Number("speed", s.vs.speed);
  }
  writer_.WriteMessage(leaders_channel_, ns, ns, row);

  if (!SceneDue(leaders_scene_index_, t)) return;
  const Eigen::Vector3d vl1(s.leaders.vl1.p.x(), s.leaders.vl1.p.y(), z);
  const Eigen::Vector3d vl2(s.leaders.vl2.p.x(), s.leaders.vl2.p.y(), z);
  const Eigen::Quaterniond identity = Eigen::Quaterniond::Identity();
  std::vector<std::string> entities;
  for (const auto& [id, p, color] : {std::tuple{"vl1", vl1, Rgba{0.9, 0.2, 0.2, 1.0}},
                                     std::tuple{"vl2", vl2, Rgba{1.0, 0.6, 0.1, 1.0}}}) {
    std::string sphere = "[";
    {
      JsonObject o(sphere);
      AppendPose(o.Nested("pose"), p, identity);
      AppendSize(o.Nested("size"), marker_size_);
      AppendColor(o.Nested("color"), color);
    }
    sphere += ']';
    entities.push_back(Entity(ns, id, {{"leader", id}}, "spheres", sphere));
  }
  std::string line = "[";
  {
    JsonObject o(line);
    o.Integer("type", 0);  // LINE_STRIP
    AppendPose(o.Nested("pose"), Eigen::Vector3d::Zero(), identity);
    o.Number("thickness", 0.2 * marker_size_).Bool("scale_invariant", false);
    std::string& points = o.Nested("points");
    points += '[';
    AppendVector3(points, vl1);
    points += ',';
    AppendVector3(points, vl2);
    points += ']';
    AppendColor(o.Nested("color"), {0.6, 0.6, 0.6, 1.0});
    o.Raw("colors", "[]").Raw("indices", "[]");
  }
  line += ']';
  entities.push_back(Entity(ns, "vl1_vl2", {}, "lines", line));
  writer_.WriteMessage(scene_leaders_channel_, ns, ns, SceneUpdate(entities));
}

void RunMcap::RecordAgent(double t, const AgentSample& a, bool scene) {
  const std::uint64_t ns = Nanoseconds(t);
  std::string row;
  Eigen::Vector3d position;
  Eigen::Quaterniond heading;
  std::string_view mode;
  if (three_d_) {
    const Unicycle3DState& z = a.state_3d;
    const ControlOutput3D& c = a.control_3d;
    mode = ControlMode3DName(c.mode);
    JsonObject(row)
        .Number("t", t)
        .Integer("agent", a.id)
        .Integer("epoch", a.epoch)
        .Number("x", z.x)
        .Number("y", z.y)
        .Number("z", z.z)
        .Number("theta", z.theta)
        .Number("phi", z.phi)
        .Number("v", z.v)
        .Number("omega", c.input.omega)
        .Number("tau", c.input.tau)
        .Number("u", c.input.u)
        .Number("ex", c.E.x())
        .Number("ey", c.E.y())
        .Number("ez", c.E.z())
        .Number("pos_err", c.pos_err)
        .String("mode", mode)
        .Bool("saturated", c.saturated);
    position = {z.x, z.y, z.z};
    heading = HeadingQuaternion(z.theta, z.phi);
  } else {
    const UnicycleState& z = a.state;
    const ControlOutput& c = a.control;
    mode = ControlModeName(c.mode);
    JsonObject(row)
        .Number("t", t)
        .Integer("agent", a.id)
        .Integer("epoch", a.epoch)
        .Number("x", z.x)
        .Number("y", z.y)
        .Number("theta", z.theta)
        .Number("v", z.v)
        .Number("omega", c.input.omega)
        .Number("u", c.input.u)
        .Number("e_l", c.errors.e_l)
        .Number("e_theta", c.errors.e_theta)
        .Number("pos_err", c.pos_err)
        .String("mode", mode)
        .Bool("saturated", c.saturated)
        .Bool("detected", a.detected);
    position = {z.x, z.y, 0.0};
    heading = HeadingQuaternion(z.theta, 0.0);
  }
  writer_.WriteMessage(agents_channel_, ns, ns, row);
  if (!scene) return;

  const auto index = static_cast<std::size_t>(a.id - 1);
  if (index >= agent_scene_index_.size() || !SceneDue(agent_scene_index_[index], t)) return;
  if (!pending_agents_.empty() && t != pending_t_) FlushScene();
  pending_t_ = t;
  const std::string id = std::to_string(a.id);
  const double size = marker_size_;
  std::string arrow = "[";
  {
    JsonObject o(arrow);
    AppendPose(o.Nested("pose"), position, heading);
    o.Number("shaft_length", 0.7 * size)
        .Number("shaft_diameter", 0.15 * size)
        .Number("head_length", 0.3 * size)
        .Number("head_diameter", 0.3 * size);
    AppendColor(o.Nested("color"), {0.2, 0.5, 1.0, 1.0});
  }
  arrow += ']';
  pending_agents_.push_back(
      Entity(ns, "agent/" + id, {{"agent", id}, {"mode", std::string(mode)}}, "arrows", arrow));

  // Where the agent should be: its slot of the formation in force, from the latest
  // leaders (eq. 2.3; 3D: r_v1 + Rz(phi_v) b), drawn in frame B's orientation.
  if (!formation_ || !leaders_ || index >= formation_->slots.size()) return;
  const Slot& slot = formation_->slots[index];
  Eigen::Vector3d slot_position;
  double frame_yaw = 0.0;
  if (three_d_) {
    const LeaderGeometry3D g = ComputeLeaderGeometry3D(Leaders3DFromSnapshot(*leaders_));
    if (!g.valid) return;
    slot_position = SlotReference3D(g, SlotVector3D(slot)).p;
    frame_yaw = g.phi_v;
  } else {
    const LeaderGeometry g = ComputeLeaderGeometry(leaders_->leaders);
    if (!g.valid) return;
    const Eigen::Vector2d p = SlotPosition(g, slot);
    slot_position = {p.x(), p.y(), 0.0};
    frame_yaw = g.phi_v;
  }
  std::string cube = "[";
  {
    JsonObject o(cube);
    AppendPose(o.Nested("pose"), slot_position, HeadingQuaternion(frame_yaw, 0.0));
    AppendSize(o.Nested("size"), 0.5 * size);
    AppendColor(o.Nested("color"), {0.2, 0.8, 0.3, 0.5});
  }
  cube += ']';
  pending_slots_.push_back(Entity(ns, "slot/" + id, {{"agent", id}}, "cubes", cube));
}

void RunMcap::FlushScene() {
  const std::uint64_t ns = Nanoseconds(pending_t_);
  if (!pending_agents_.empty()) {
    writer_.WriteMessage(scene_agents_channel_, ns, ns, SceneUpdate(pending_agents_));
  }
  if (!pending_slots_.empty()) {
    writer_.WriteMessage(scene_slots_channel_, ns, ns, SceneUpdate(pending_slots_));
  }
  pending_agents_.clear();
  pending_slots_.clear();
}

void RunMcap::Finish() {
  FlushScene();
  writer_.Close();
}

}  // namespace swarm
