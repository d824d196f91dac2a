#include "sim/record/run_mcap.h"

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <nlohmann/json.hpp>

#include "agent/control/formation_controller.h"
#include "agent/control/formation_controller3d.h"
#include "agent/control/formation_errors.h"
#include "agent/control/virtual_leaders.h"
#include "sim/record/foxglove_schemas.h"

namespace swarm {
namespace {

// Ordered: fields keep the order of agents.csv and the IDL, for the humans reading them.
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

json Time(std::uint64_t ns) { return {{"sec", ns / 1000000000ULL}, {"nsec", ns % 1000000000ULL}}; }

/// Scene coordinates: the micrometre is far below what a panel shows, and keeps the
/// numbers short.
double Rounded(double x) { return std::isfinite(x) ? std::round(x * 1e6) / 1e6 : 0.0; }

json Vector3(const Eigen::Vector3d& p) {
  return {{"x", Rounded(p.x())}, {"y", Rounded(p.y())}, {"z", Rounded(p.z())}};
}

json Pose(const Eigen::Vector3d& position, const Eigen::Quaterniond& q) {
  return {{"position", Vector3(position)},
          {"orientation", {{"x", q.x()}, {"y", q.y()}, {"z", q.z()}, {"w", q.w()}}}};
}

json Color(double r, double g, double b, double a) {
  return {{"r", r}, {"g", g}, {"b", b}, {"a", a}};
}

/// A foxglove.SceneEntity with every field the schema lists (the primitives empty).
json Entity(std::uint64_t ns, const std::string& id, json metadata) {
  return {{"timestamp", Time(ns)},
          {"frame_id", "world"},
          {"id", id},
          {"lifetime", {{"sec", 0}, {"nsec", 0}}},  // until replaced
          {"frame_locked", false},
          {"metadata", std::move(metadata)},
          {"arrows", json::array()},
          {"cubes", json::array()},
          {"spheres", json::array()},
          {"cylinders", json::array()},
          {"lines", json::array()},
          {"triangles", json::array()},
          {"texts", json::array()},
          {"models", json::array()}};
}

json KeyValue(const std::string& key, const std::string& value) {
  return {{"key", key}, {"value", value}};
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
  const std::uint16_t agent_schema =
      three_d_
          ? writer_.AddSchema(
                "swarm.AgentState3D", "jsonschema",
                JsonSchema("swarm.AgentState3D",
                           "One 3D agent at one recorded tick (an agents.csv row)", kAgentFields3D))
          : writer_.AddSchema(
                "swarm.AgentState", "jsonschema",
                JsonSchema("swarm.AgentState", "One agent at one recorded tick (an agents.csv row)",
                           kAgentFields2D));
  const std::uint16_t leader_schema =
      three_d_ ? writer_.AddSchema(
                     "swarm.LeaderState3D", "jsonschema",
                     JsonSchema("swarm.LeaderState3D",
                                "Both virtual leaders at one recorded tick (a leaders.csv row)",
                                kLeaderFields3D))
               : writer_.AddSchema(
                     "swarm.LeaderState", "jsonschema",
                     JsonSchema("swarm.LeaderState",
                                "Both virtual leaders at one recorded tick (a leaders.csv row)",
                                kLeaderFields2D));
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
  json row = {{"t", t},
              {"vl1_x", s.leaders.vl1.p.x()},
              {"vl1_y", s.leaders.vl1.p.y()},
              {"vl2_x", s.leaders.vl2.p.x()},
              {"vl2_y", s.leaders.vl2.p.y()},
              {"frame_angle", s.vs.frame_angle},
              {"path_heading", s.vs.path_heading},
              {"speed", s.vs.speed}};
  // Both leaders fly at the VS altitude (as in leaders.csv).
  const double z = three_d_ ? s.vertical.z : 0.0;
  if (three_d_) {
    row["vl1_z"] = z;
    row["vl2_z"] = z;
  }
  writer_.WriteMessage(leaders_channel_, ns, ns, row.dump());

  if (!SceneDue(leaders_scene_index_, t)) return;
  const Eigen::Vector3d vl1(s.leaders.vl1.p.x(), s.leaders.vl1.p.y(), z);
  const Eigen::Vector3d vl2(s.leaders.vl2.p.x(), s.leaders.vl2.p.y(), z);
  const Eigen::Quaterniond identity = Eigen::Quaterniond::Identity();
  const double size = marker_size_;
  std::vector<std::string> entities;
  for (const auto& [id, p, color] : {std::tuple{"vl1", vl1, Color(0.9, 0.2, 0.2, 1.0)},
                                     std::tuple{"vl2", vl2, Color(1.0, 0.6, 0.1, 1.0)}}) {
    json e = Entity(ns, id, json::array({KeyValue("leader", id)}));
    e["spheres"].push_back({{"pose", Pose(p, identity)},
                            {"size", {{"x", size}, {"y", size}, {"z", size}}},
                            {"color", color}});
    entities.push_back(e.dump());
  }
  json line = Entity(ns, "vl1_vl2", json::array());
  line["lines"].push_back({{"type", 0},  // LINE_STRIP
                           {"pose", Pose(Eigen::Vector3d::Zero(), identity)},
                           {"thickness", 0.2 * size},
                           {"scale_invariant", false},
                           {"points", json::array({Vector3(vl1), Vector3(vl2)})},
                           {"color", Color(0.6, 0.6, 0.6, 1.0)},
                           {"colors", json::array()},
                           {"indices", json::array()}});
  entities.push_back(line.dump());
  writer_.WriteMessage(scene_leaders_channel_, ns, ns, SceneUpdate(entities));
}

void RunMcap::RecordAgent(double t, const AgentSample& a) {
  const std::uint64_t ns = Nanoseconds(t);
  json row;
  Eigen::Vector3d position;
  Eigen::Quaterniond heading;
  std::string mode;
  if (three_d_) {
    const Unicycle3DState& z = a.state_3d;
    const ControlOutput3D& c = a.control_3d;
    mode = std::string(ControlMode3DName(c.mode));
    row = {{"t", t},
           {"agent", a.id},
           {"epoch", a.epoch},
           {"x", z.x},
           {"y", z.y},
           {"z", z.z},
           {"theta", z.theta},
           {"phi", z.phi},
           {"v", z.v},
           {"omega", c.input.omega},
           {"tau", c.input.tau},
           {"u", c.input.u},
           {"ex", c.E.x()},
           {"ey", c.E.y()},
           {"ez", c.E.z()},
           {"pos_err", c.pos_err},
           {"mode", mode},
           {"saturated", c.saturated}};
    position = {z.x, z.y, z.z};
    heading = HeadingQuaternion(z.theta, z.phi);
  } else {
    const UnicycleState& z = a.state;
    const ControlOutput& c = a.control;
    mode = std::string(ControlModeName(c.mode));
    row = {{"t", t},
           {"agent", a.id},
           {"epoch", a.epoch},
           {"x", z.x},
           {"y", z.y},
           {"theta", z.theta},
           {"v", z.v},
           {"omega", c.input.omega},
           {"u", c.input.u},
           {"e_l", c.errors.e_l},
           {"e_theta", c.errors.e_theta},
           {"pos_err", c.pos_err},
           {"mode", mode},
           {"saturated", c.saturated},
           {"detected", a.detected}};
    position = {z.x, z.y, 0.0};
    heading = HeadingQuaternion(z.theta, 0.0);
  }
  writer_.WriteMessage(agents_channel_, ns, ns, row.dump());

  const auto index = static_cast<std::size_t>(a.id - 1);
  if (index >= agent_scene_index_.size() || !SceneDue(agent_scene_index_[index], t)) return;
  if (!pending_agents_.empty() && t != pending_t_) FlushScene();
  pending_t_ = t;
  const std::string id = std::to_string(a.id);
  const double size = marker_size_;
  json agent =
      Entity(ns, "agent/" + id, json::array({KeyValue("agent", id), KeyValue("mode", mode)}));
  agent["arrows"].push_back({{"pose", Pose(position, heading)},
                             {"shaft_length", 0.7 * size},
                             {"shaft_diameter", 0.15 * size},
                             {"head_length", 0.3 * size},
                             {"head_diameter", 0.3 * size},
                             {"color", Color(0.2, 0.5, 1.0, 1.0)}});
  pending_agents_.push_back(agent.dump());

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
  json cube = Entity(ns, "slot/" + id, json::array({KeyValue("agent", id)}));
  cube["cubes"].push_back({{"pose", Pose(slot_position, HeadingQuaternion(frame_yaw, 0.0))},
                           {"size", {{"x", 0.5 * size}, {"y", 0.5 * size}, {"z", 0.5 * size}}},
                           {"color", Color(0.2, 0.8, 0.3, 0.5)}});
  pending_slots_.push_back(cube.dump());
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
