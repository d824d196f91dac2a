#include "config/scenario/scenario_loader.h"

#include <algorithm>
#include <cmath>
#include <optional>
#include <random>

#include "agent/control/geometry.h"
#include "agent/control/number_text.h"
#include "config/scenario/did_you_mean.h"
#include "config/scenario/scenario_rules.h"
#include "config/scenario/yaml_reader.h"

// The section readers: YAML -> Scenario, value by value (yaml_reader.h); the rules between
// values that are not about YAML are scenario_rules.h's.

namespace swarm {
namespace {

using yaml_reader::Diagnostics;
using yaml_reader::LoadYaml;
using yaml_reader::MapReader;
using yaml_reader::ReadFile;
using yaml_reader::Rule;

// A rule of scenario_rules.h, at the line of the key it names (or its nearest parent).
void Report(Diagnostics& diag, const YAML::Node& root, const RuleViolation& v) {
  const YAML::Node near = yaml_reader::NodeAtOrAncestor(root, v.key);
  diag.Report(near, v.names_value ? v.key + " = " + MapReader::Text(near) + ": " + v.rule : v.rule);
}

void ReportFormationErrors(Diagnostics& diag, const YAML::Node& near,
                           const std::vector<std::string>& errors) {
  for (const auto& e : errors) diag.Report(near, e);
}

// One slot of a formation file: {d, alpha} in 2D; {d, alpha, z} or {b: [x, y, z]} in 3D.
std::optional<Slot> ReadSlot(Diagnostics& diag, const YAML::Node& node, const std::string& key,
                             AgentModel model) {
  MapReader s(diag, node, key);
  if (!s.valid()) return std::nullopt;
  const std::size_t before = diag.count();
  Slot slot;
  if (model == AgentModel::k2D) {
    for (const char* k3 : {"z", "b"}) {
      if (s.Has(k3)) diag.Report(s.Child(k3), s.Key(k3) + ": only for model 3d (this run is 2d)");
    }
    slot.d = s.Number("d", std::nullopt, Rule::kPositive);
    slot.alpha = s.Angle("alpha", std::nullopt);
  } else if (s.Has("b")) {
    for (const char* polar : {"d", "alpha", "z"}) {
      if (s.Has(polar)) {
        diag.Report(s.Child(polar), s.Key(polar) + ": give either b or {d, alpha, z}, not both");
      }
    }
    const YAML::Node b = s.Child("b");
    if (!b.IsSequence() || b.size() != 3) {
      diag.Report(b, s.Key("b") + " = " + MapReader::Text(b) + ": must be [x, y, z]");
      return std::nullopt;
    }
    double v[3];
    for (std::size_t i = 0; i < 3; ++i) {
      v[i] = MapReader::CheckNumber(diag, b[i], s.Key("b") + "[" + std::to_string(i) + "]",
                                    Rule::kFinite, false);
    }
    slot.d = std::hypot(v[0], v[1]);
    slot.alpha = slot.d > 0.0 ? std::atan2(v[1], v[0]) : 0.0;
    slot.z = v[2];
  } else {
    slot.d = s.Number("d", std::nullopt, Rule::kNonNegative);
    slot.alpha = s.Angle("alpha", slot.d == 0.0 ? std::optional<double>(0.0) : std::nullopt);
    slot.z = s.Number("z", 0.0, Rule::kFinite);
  }
  if (diag.count() != before) return std::nullopt;
  return slot;
}

// The message for a formation or shape name that is not built in (or not for this model).
std::string UnknownFormation(const std::string& name, AgentModel model, const char* what,
                             const std::string& alternative = "") {
  const std::vector<std::string> names = BuiltinFormationNames(model);
  const std::vector<std::string> all = BuiltinFormationNames(AgentModel::k3D);
  if (model == AgentModel::k2D && std::find(all.begin(), all.end(), name) != all.end()) {
    return name + ": a 3D " + what + ": only for model 3d (this run is 2d)";
  }
  return name + ": unknown " + what + " (built-in: " + JoinNames(names) + alternative + ")" +
         DidYouMean(name, names);
}

// formation: NAME | {name, slots: [...]} | {shape: NAME, spacing} (any built-in but the 3D
//            ones) | {shape: polygon, radius | spacing, phase}
//            | 3D: {shape: two_ring, radius, height, phase} | {shape: octahedron, radius}
std::optional<Formation> ReadFormation(Diagnostics& diag, const YAML::Node& node,
                                       const std::string& path, int agent_count, AgentModel model) {
  if (node.IsScalar()) {
    std::string why;
    auto f = BuiltinFormation(node.Scalar(), agent_count, model, &why);
    if (!f) {
      diag.Report(node, path + " = " +
                            (why.empty() ? UnknownFormation(node.Scalar(), model, "formation",
                                                            "; or a mapping with slots")
                                         : node.Scalar() + ": " + why));
      return std::nullopt;
    }
    ReportFormationErrors(diag, node, ValidateFormation(*f, agent_count, path, model));
    return f;
  }
  MapReader map(diag, node, path);
  if (!map.valid()) return std::nullopt;
  Formation f;
  if (map.Has("shape")) {
    const std::string shape = map.String("shape", std::nullopt);
    const std::vector<std::string> names = BuiltinFormationNames(model);
    if (std::find(names.begin(), names.end(), shape) == names.end()) {
      diag.Report(map.Child("shape"),
                  map.Key("shape") + " = " + UnknownFormation(shape, model, "shape"));
      return std::nullopt;
    }
    const std::size_t before = diag.count();
    if (shape == "octahedron" || shape == "two_ring" || (shape == "polygon" && map.Has("radius"))) {
      if (map.Has("spacing")) {
        diag.Report(map.Child("spacing"),
                    map.Key("spacing") + ": " +
                        (shape == "polygon" ? "give radius or spacing, not both"
                                            : "not for " + shape + " (its size is its radius)"));
        return std::nullopt;
      }
      const double radius = map.Number("radius", 10.0, Rule::kPositive);
      if (shape == "octahedron") {
        f = OctahedronFormation(radius);
      } else if (shape == "two_ring") {
        const double height = map.Number("height", 5.0, Rule::kNonNegative);
        const double phase = map.Angle("phase", 0.0);
        if (agent_count < 4 || agent_count % 2 != 0) {
          diag.Report(map.Child("shape"), map.Key("shape") +
                                              " = two_ring: needs an even agent "
                                              "count >= 4 (the run has " +
                                              std::to_string(agent_count) + ")");
          return std::nullopt;
        }
        f = TwoRingFormation(agent_count, radius, height, phase);
      } else {
        f = RegularPolygonFormation(agent_count, radius, map.Angle("phase", 0.0));
      }
    } else {
      // The generated shapes: their spacing (the least distance between two slots) or the
      // shape's default; a polygon also turns by its phase.
      std::optional<double> spacing;
      if (map.Has("spacing")) spacing = map.Number("spacing", std::nullopt, Rule::kPositive);
      const double phase = shape == "polygon" ? map.Angle("phase", 0.0) : 0.0;
      if (diag.count() != before) return std::nullopt;
      std::string why;
      auto built = BuiltinFormation(shape, agent_count, model, &why, spacing);
      if (!built) {
        // CheckSpacing's reason names the spacing itself ("spacing = ..."); any other is
        // about the shape.
        const bool about_spacing = spacing && why.rfind("spacing = ", 0) == 0;
        diag.Report(about_spacing ? map.Child("spacing") : map.Child("shape"),
                    about_spacing ? map.Key(why) : map.Key("shape") + " = " + shape + ": " + why);
        return std::nullopt;
      }
      f = *built;
      if (phase != 0.0) {
        f = RegularPolygonFormation(agent_count, f.slots.front().d, phase);
      }
    }
    f.name = map.String("name", shape);
    if (diag.count() != before) return std::nullopt;
  } else {
    f.name = map.String("name", std::nullopt);
    const YAML::Node slots = map.Child("slots");
    const char* what = model == AgentModel::k3D ? "a list of {d, alpha, z} or {b: [x, y, z]}"
                                                : "a list of {d, alpha}";
    if (!slots) {
      map.Missing("slots", what);
      return std::nullopt;
    }
    if (!slots.IsSequence()) {
      diag.Report(slots, map.Key("slots") + ": must be " + what);
      return std::nullopt;
    }
    // Per-slot values are checked here, where their line and text are known; the rules
    // between slots (distinct points, count) are ValidateFormation's.
    const std::size_t before = diag.count();
    for (std::size_t i = 0; i < slots.size(); ++i) {
      if (auto slot =
              ReadSlot(diag, slots[i], map.Key("slots") + "[" + std::to_string(i) + "]", model)) {
        f.slots.push_back(*slot);
      }
    }
    if (diag.count() != before) return std::nullopt;
  }
  const std::vector<std::string> errors = ValidateFormation(f, agent_count, path, model);
  ReportFormationErrors(diag, node, errors);
  if (!errors.empty()) return std::nullopt;
  return f;
}

Sinusoid ReadSinusoid(Diagnostics& diag, MapReader& parent, const std::string& key) {
  const YAML::Node n = parent.Child(key);
  if (!n) return Sinusoid{};
  if (n.IsScalar()) {
    return Sinusoid::Constant(
        MapReader::CheckNumber(diag, n, parent.Key(key), Rule::kFinite, false));
  }
  MapReader m(diag, n, parent.Key(key));
  Sinusoid s;
  if (!m.valid()) return s;
  s.offset = m.Number("offset", 0.0, Rule::kFinite);
  s.amplitude = m.Number("amplitude", 0.0, Rule::kFinite);
  s.frequency = m.Number("frequency", 0.0, Rule::kFinite);
  s.phase = m.Angle("phase", 0.0);
  return s;
}

void ReadLeader(Diagnostics& diag, MapReader& root, Scenario* sc) {
  const YAML::Node node = root.Child("leader");
  if (!node) {
    root.Missing("leader", "a mapping");
    return;
  }
  MapReader m(diag, node, "leader");
  if (!m.valid()) return;
  const YAML::Node pos = m.Child("position");
  if (!pos) {
    m.Missing("position", "[x, y]");
  } else if (!pos.IsSequence() || pos.size() != 2) {
    diag.Report(pos, "leader.position = " + MapReader::Text(pos) + ": must be [x, y]");
  } else {
    sc->leader_initial.position.x() =
        MapReader::CheckNumber(diag, pos[0], "leader.position[0]", Rule::kFinite, false);
    sc->leader_initial.position.y() =
        MapReader::CheckNumber(diag, pos[1], "leader.position[1]", Rule::kFinite, false);
  }
  sc->leader_initial.path_heading = m.Angle("path_heading", std::nullopt);
  sc->leader_initial.speed = m.Number("speed", std::nullopt, Rule::kFinite);
  sc->leader_initial.frame_angle = m.Angle("frame_angle", 0.0);
  sc->leader.vl2_distance = m.Number("vl2_distance", std::nullopt, Rule::kPositive);
  sc->leader.path_rate = ReadSinusoid(diag, m, "path_rate");
  sc->leader.speed_rate = ReadSinusoid(diag, m, "speed_rate");
  if (sc->model == AgentModel::k3D) {
    sc->leader_initial.altitude = m.Number("altitude", 0.0, Rule::kFinite);
    sc->leader.climb_rate = ReadSinusoid(diag, m, "climb_rate");
  } else {
    for (const char* key : {"altitude", "climb_rate"}) {
      if (m.Has(key)) {
        diag.Report(m.Child(key), m.Key(key) + ": only for model 3d (this run is 2d)");
      }
    }
  }

  const YAML::Node frame = m.Child("frame");
  if (!frame) {
    m.Missing("frame", "{mode: follow_path | rate | vl2_speed}");
    return;
  }
  MapReader f(diag, frame, "leader.frame");
  if (!f.valid()) return;
  const std::string mode = f.String("mode", std::nullopt);
  // Keys of the other modes would be silently ignored: name them.
  for (const auto& [key, owner] : {std::pair<const char*, const char*>{"rate", "rate"},
                                   std::pair<const char*, const char*>{"vl2_speed", "vl2_speed"}}) {
    if (mode != owner && !mode.empty() && f.Has(key)) {
      diag.Report(f.Child(key),
                  f.Key(key) + ": only used with mode " + owner + " (mode is " + mode + ")");
    }
  }
  if (mode == "follow_path") {
    sc->leader.frame_mode = FrameMode::kFollowPath;
  } else if (mode == "rate") {
    sc->leader.frame_mode = FrameMode::kRate;
    sc->leader.frame_rate = ReadSinusoid(diag, f, "rate");
  } else if (mode == "vl2_speed") {
    sc->leader.frame_mode = FrameMode::kVl2Speed;
    const std::size_t before = diag.count();
    sc->leader.vl2_speed = f.Number("vl2_speed", std::nullopt, Rule::kPositive);
    if (diag.count() == before && sc->leader.vl2_speed <= std::abs(sc->leader_initial.speed)) {
      diag.Report(f.Child("vl2_speed"),
                  "leader.frame.vl2_speed = " + MapReader::Text(f.Child("vl2_speed")) +
                      ": must exceed |leader.speed| (VL2 cannot keep distance d_v otherwise)");
    }
    if (sc->leader.speed_rate.offset != 0.0 || sc->leader.speed_rate.amplitude != 0.0) {
      diag.Report(m.Child("speed_rate"),
                  "leader.speed_rate: must be 0 with frame.mode vl2_speed (the speed ratio "
                  "would leave eq. 2.17's feasible set)");
    }
  } else if (!mode.empty()) {
    diag.Report(f.Child("mode"),
                "leader.frame.mode = " + mode + ": must be one of follow_path, rate, vl2_speed");
  }
}

// controller.robust (eq. 3.6-3.12): {rho, epsilon, k, enabled} for both models, and for
// the 2D channels weights: {distance, angle}. Presence turns the redesign on;
// `enabled: false` keeps the numbers in the file while running the nominal law. The keys
// both models share go to `o`, the 2D weights to `weights_2d` (nullptr in 3D runs, where
// they are refused: the three axes share one unit, so Q = I, docs/math.md section 5.3).
// False when the section is not a mapping (`o` then keeps its values).
bool ReadRobust(Diagnostics& diag, const YAML::Node& node, RobustOptions3D* o,
                RobustOptions* weights_2d) {
  MapReader rr(diag, node, "controller.robust");
  if (!rr.valid()) return false;
  o->enabled = true;
  if (rr.Has("enabled")) {
    const YAML::Node e = rr.Child("enabled");
    if (!e.IsScalar() || (e.Scalar() != "true" && e.Scalar() != "false")) {
      diag.Report(e,
                  "controller.robust.enabled = " + MapReader::Text(e) + ": must be true or false");
    } else {
      o->enabled = e.Scalar() == "true";
    }
  }
  o->rho = rr.Number("rho", std::nullopt, Rule::kNonNegative);
  o->epsilon = rr.Number("epsilon", std::nullopt, Rule::kPositive);
  if (const YAML::Node w = rr.Child("weights")) {
    if (!weights_2d) {
      diag.Report(w,
                  "controller.robust.weights: only for model 2d (the 3D axes share one unit, m: "
                  "Q = I, docs/math.md section 5.3)");
    } else {
      MapReader wr(diag, w, "controller.robust.weights");
      if (wr.valid()) {
        weights_2d->weight_distance =
            wr.Number("distance", weights_2d->weight_distance, Rule::kPositive);
        weights_2d->weight_angle = wr.Number("angle", weights_2d->weight_angle, Rule::kPositive);
      }
    }
  }
  const std::size_t before = diag.count();
  o->k = rr.Number("k", 0.0, Rule::kNonNegative);
  if (diag.count() == before && !(o->k < 1.0)) {
    diag.Report(rr.Child("k"), "controller.robust.k = " + MapReader::Text(rr.Child("k")) +
                                   ": must be < 1 (|delta| <= rho + k |du| needs k in [0, 1))");
  }
  return true;
}

// The keys of the 2D options that both models' robust terms share.
RobustOptions3D CommonRobustOptions(const RobustOptions& o) {
  return {o.enabled, o.rho, o.k, o.epsilon};
}

// controller (3D): {gains_3d: {j: [3], k: [3]}, limits: {omega_max, tau_max, u_max, v_min,
// v_max}, singular_speed, fallback_accel_max, fallback_brake_gain, robust}. The 2D-only keys are
// refused by name (they would otherwise be silently meaningless).
void ReadController3D(Diagnostics& diag, MapReader& m, ControllerOptions3D* c) {
  for (const char* key : {"gains", "standstill", "singular_distance", "fallback_omega_max"}) {
    if (m.Has(key)) {
      diag.Report(m.Child(key), m.Key(key) + ": only for model 2d (3D runs use gains_3d)");
    }
  }
  if (const YAML::Node g = m.Child("gains_3d")) {
    MapReader gains(diag, g, "controller.gains_3d");
    if (gains.valid()) {
      for (const char* name : {"j", "k"}) {
        Eigen::Vector3d& v = std::string(name) == "j" ? c->gains.j : c->gains.k;
        const YAML::Node n = gains.Child(name);
        if (!n) {
          gains.Missing(name, "[x, y, z] of gains > 0");
          continue;
        }
        if (!n.IsSequence() || n.size() != 3) {
          diag.Report(n, gains.Key(name) + " = " + MapReader::Text(n) +
                             ": must be [x, y, z] (one gain per axis)");
          continue;
        }
        for (std::size_t i = 0; i < 3; ++i) {
          v(static_cast<Eigen::Index>(i)) = MapReader::CheckNumber(
              diag, n[i], gains.Key(name) + "[" + std::to_string(i) + "]", Rule::kPositive, false);
        }
      }
    }
  }
  c->singular_speed = m.Number("singular_speed", c->singular_speed, Rule::kPositive);
  c->fallback_accel_max = m.Number("fallback_accel_max", c->fallback_accel_max, Rule::kPositive);
  c->fallback_brake_gain = m.Number("fallback_brake_gain", c->fallback_brake_gain, Rule::kPositive);
  if (const YAML::Node lim = m.Child("limits")) {
    MapReader l(diag, lim, "controller.limits");
    if (l.valid()) {
      InputLimits3D& o = c->limits;
      const std::size_t before = diag.count();
      if (l.Has("omega_max")) o.omega_max = l.Number("omega_max", std::nullopt, Rule::kPositive);
      if (l.Has("tau_max")) o.tau_max = l.Number("tau_max", std::nullopt, Rule::kPositive);
      if (l.Has("u_max")) o.u_max = l.Number("u_max", std::nullopt, Rule::kPositive);
      if (l.Has("v_min")) o.v_min = l.Number("v_min", std::nullopt, Rule::kFinite);
      if (l.Has("v_max")) o.v_max = l.Number("v_max", std::nullopt, Rule::kFinite);
      if (diag.count() == before && !(o.v_min < o.v_max)) {
        diag.Report(l.Child("v_max"),
                    "controller.limits.v_max = " + MapReader::Text(l.Child("v_max")) +
                        ": must exceed v_min");
      }
    }
  }
  if (const YAML::Node r = m.Child("robust")) ReadRobust(diag, r, &c->robust, nullptr);
}

void ReadController(Diagnostics& diag, MapReader& root, Scenario* sc) {
  const YAML::Node node = root.Child("controller");
  if (!node) return;  // the paper's defaults
  MapReader m(diag, node, "controller");
  if (!m.valid()) return;
  // law: hold | continuous (docs/math.md section 8; for 3D agents section 8.7).
  if (const YAML::Node law = m.Child("law")) {
    const std::optional<ControlLaw> parsed =
        law.IsScalar() ? ControlLawFromName(law.Scalar()) : std::nullopt;
    if (parsed) {
      sc->controller.law = *parsed;
      sc->controller_3d.law = *parsed;
    } else {
      diag.Report(law,
                  "controller.law = " + MapReader::Text(law) +
                      ": must be hold (the law designed for the sample-and-hold) or "
                      "continuous (eq. 2.9 / 2.16 evaluated at each tick and held)" +
                      (law.IsScalar() ? DidYouMean(law.Scalar(), {"hold", "continuous"}) : ""));
    }
  }
  if (sc->model == AgentModel::k3D) {
    ReadController3D(diag, m, &sc->controller_3d);
    return;
  }
  ControllerOptions* c = &sc->controller;
  if (m.Has("gains_3d")) {
    diag.Report(m.Child("gains_3d"), "controller.gains_3d: only for model 3d (this run is 2d)");
  }
  if (const YAML::Node g = m.Child("gains")) {
    MapReader gains(diag, g, "controller.gains");
    for (const char* channel : {"distance", "angle"}) {
      if (!gains.valid()) break;
      ChannelGains& cg = std::string(channel) == "distance" ? c->gains.distance : c->gains.angle;
      if (const YAML::Node ch = gains.Child(channel)) {
        MapReader r(diag, ch, gains.Key(channel));
        if (!r.valid()) continue;
        cg.lambda = r.Number("lambda", cg.lambda, Rule::kPositive);
        cg.gamma = r.Number("gamma", cg.gamma, Rule::kPositive);
        if (cg.lambda == cg.gamma) {
          diag.Report(ch, gains.Key(channel) +
                              ": lambda == gamma: must differ (the closed-loop poles -lambda, "
                              "-gamma are distinct in eq. 2.9's analysis)");
        }
      }
    }
  }
  c->singular_speed = m.Number("singular_speed", c->singular_speed, Rule::kPositive);
  c->singular_distance = m.Number("singular_distance", c->singular_distance, Rule::kPositive);
  c->fallback_omega_max = m.Number("fallback_omega_max", c->fallback_omega_max, Rule::kPositive);
  c->fallback_accel_max = m.Number("fallback_accel_max", c->fallback_accel_max, Rule::kPositive);
  c->fallback_brake_gain = m.Number("fallback_brake_gain", c->fallback_brake_gain, Rule::kPositive);
  if (const YAML::Node lim = m.Child("limits")) {
    MapReader l(diag, lim, "controller.limits");
    if (l.valid()) {
      InputLimits& o = c->limits;
      const std::size_t before = diag.count();
      if (l.Has("omega_max")) o.omega_max = l.Number("omega_max", std::nullopt, Rule::kPositive);
      if (l.Has("u_max")) o.u_max = l.Number("u_max", std::nullopt, Rule::kPositive);
      if (l.Has("v_min")) o.v_min = l.Number("v_min", std::nullopt, Rule::kFinite);
      if (l.Has("v_max")) o.v_max = l.Number("v_max", std::nullopt, Rule::kFinite);
      if (l.Has("tau_max")) {
        diag.Report(l.Child("tau_max"),
                    "controller.limits.tau_max: only for model 3d (a 2D agent has no climb rate)");
      }
      if (diag.count() == before && !(o.v_min < o.v_max)) {
        diag.Report(l.Child("v_max"),
                    "controller.limits.v_max = " + MapReader::Text(l.Child("v_max")) +
                        ": must exceed v_min");
      }
    }
  }
  if (const YAML::Node r = m.Child("robust")) {
    RobustOptions3D common = CommonRobustOptions(c->robust);
    if (ReadRobust(diag, r, &common, &c->robust)) {
      c->robust.enabled = common.enabled;
      c->robust.rho = common.rho;
      c->robust.k = common.k;
      c->robust.epsilon = common.epsilon;
    }
  }
  if (const YAML::Node s = m.Child("standstill")) {
    MapReader st(diag, s, "controller.standstill");
    if (!st.valid()) return;
    StandstillOptions& o = c->standstill;
    if (st.Has("enabled")) {
      const YAML::Node e = st.Child("enabled");
      if (!e.IsScalar() || (e.Scalar() != "true" && e.Scalar() != "false")) {
        diag.Report(
            e, "controller.standstill.enabled = " + MapReader::Text(e) + ": must be true or false");
      } else {
        o.enabled = e.Scalar() == "true";
      }
    }
    const std::size_t before = diag.count();
    o.enter_speed = st.Number("enter_speed", o.enter_speed, Rule::kPositive);
    o.exit_speed = st.Number("exit_speed", o.exit_speed, Rule::kPositive);
    if (diag.count() == before && o.exit_speed <= o.enter_speed) {
      diag.Report(st.Child("exit_speed"),
                  "controller.standstill.exit_speed = " + MapReader::Text(st.Child("exit_speed")) +
                      ": must exceed enter_speed (the switching "
                      "hysteresis)");
    }
    if (const YAML::Node g = st.Child("gains")) {
      MapReader gains(diag, g, "controller.standstill.gains");
      if (gains.valid()) {
        o.gains.M = gains.Number("M", o.gains.M, Rule::kPositive);
        o.gains.k1 = gains.Number("k1", o.gains.k1, Rule::kPositive);
        o.gains.k2 = gains.Number("k2", o.gains.k2, Rule::kPositive);
        o.gains.kv = gains.Number("kv", o.gains.kv, Rule::kPositive);
      }
    }
  }
}

// surveillance: {target: {position, heading, speed, turn_rate}, uav: {v_min, v_max},
// sensor: {gamma, l_min, l_max}, radius, frame_rate, frame_angle, count: plan | N,
// alpha_1, spacing: full | half}. The target is VL1, so `leader` and `formation` come from
// here (and from the planner) and may not be given; `agents` defaults to every UAV on its
// slot with the velocity the circle asks for (eq. 4.5).
void ReadSurveillance(Diagnostics& diag, MapReader& root, std::optional<int> agent_count,
                      Scenario* sc) {
  const YAML::Node node = root.Child("surveillance");
  MapReader m(diag, node, "surveillance");
  if (!m.valid()) return;
  for (const char* key : {"leader", "formation", "reshapes"}) {
    if (root.Has(key)) {
      diag.Report(root.Child(key), std::string(key) +
                                       ": not allowed in a surveillance scenario (VL1 is the "
                                       "target and the slots come from the planner)");
    }
  }
  SurveillanceSetup& s = sc->surveillance;
  s.enabled = true;
  const std::size_t before = diag.count();

  if (const YAML::Node t = m.Child("target")) {
    MapReader tr(diag, t, "surveillance.target");
    if (tr.valid()) {
      const YAML::Node pos = tr.Child("position");
      if (!pos || !pos.IsSequence() || pos.size() != 2) {
        diag.Report(pos ? pos : t,
                    "surveillance.target.position = " + MapReader::Text(pos) + ": must be [x, y]");
      } else {
        s.target.position.x() = MapReader::CheckNumber(
            diag, pos[0], "surveillance.target.position[0]", Rule::kFinite, false);
        s.target.position.y() = MapReader::CheckNumber(
            diag, pos[1], "surveillance.target.position[1]", Rule::kFinite, false);
      }
      s.target.heading = tr.Angle("heading", 0.0);
      s.target.speed = tr.Number("speed", std::nullopt, Rule::kNonNegative);
      s.target.turn_rate = ReadSinusoid(diag, tr, "turn_rate");
    }
  } else {
    m.Missing("target", "{position, heading, speed, turn_rate}");
  }
  if (const YAML::Node u = m.Child("uav")) {
    MapReader ur(diag, u, "surveillance.uav");
    if (ur.valid()) {
      s.v_min = ur.Number("v_min", std::nullopt, Rule::kPositive);
      s.v_max = ur.Number("v_max", std::nullopt, Rule::kPositive);
    }
  } else {
    m.Missing("uav", "{v_min, v_max}");
  }
  if (const YAML::Node se = m.Child("sensor")) {
    MapReader sr(diag, se, "surveillance.sensor");
    if (sr.valid()) {
      s.sensor.gamma = sr.Angle("gamma", std::nullopt);
      s.sensor.l_min = sr.Number("l_min", std::nullopt, Rule::kNonNegative);
      s.sensor.l_max = sr.Number("l_max", std::nullopt, Rule::kPositive);
    }
  } else {
    m.Missing("sensor", "{gamma, l_min, l_max}");
  }
  const std::optional<double> radius =
      m.Has("radius") ? std::optional<double>(m.Number("radius", std::nullopt, Rule::kPositive))
                      : std::nullopt;
  s.frame_rate = m.Number("frame_rate", std::nullopt, Rule::kFinite);
  const double frame_angle = m.Angle("frame_angle", 0.0);
  const std::optional<double> alpha_1 =
      m.Has("alpha_1") ? std::optional<double>(m.Angle("alpha_1", std::nullopt)) : std::nullopt;
  std::optional<int> count;
  int spares = 0;
  if (const YAML::Node c = m.Child("count")) {
    long value = 0;
    const std::string text = c.IsScalar() ? c.Scalar() : "";
    // `plan+K`: N* and K spares, so that the swarm survives K lost UAVs still covering.
    const bool plan_plus = text.rfind("plan+", 0) == 0;
    if (text == "plan") {
    } else if (plan_plus && text.size() > 5 && ParseLongText(text.substr(5), &value) &&
               value >= 0 && value <= 100) {
      spares = static_cast<int>(value);
    } else if (plan_plus || !c.IsScalar() || !ParseLongText(text, &value) || value < 1 ||
               value > 10000) {
      diag.Report(c, "surveillance.count = " + MapReader::Text(c) +
                         ": must be `plan` (the planner's N*), `plan+K` (N* and K spares, K in "
                         "[0, 100]) or an integer in [1, 10000]");
    } else {
      count = static_cast<int>(value);
    }
  }
  std::optional<bool> half;
  if (const YAML::Node sp = m.Child("spacing")) {
    if (sp.IsScalar() && (sp.Scalar() == "full" || sp.Scalar() == "half")) {
      half = sp.Scalar() == "half";
    } else {
      diag.Report(sp, "surveillance.spacing = " + MapReader::Text(sp) +
                          ": must be full (2 pi / N, case I) or half (pi / N, case II)");
    }
  }
  if (diag.count() != before) return;

  SurveillanceRequest request;
  request.radius = radius;
  request.alpha_1 = alpha_1;
  request.count = count;
  request.spares = spares;
  request.half = half;
  request.frame_angle = frame_angle;
  request.agent_count = agent_count;
  request.agents_listed = root.Has("agents");
  for (const RuleViolation& v : DeriveSurveillance(request, sc)) Report(diag, root.node(), v);
}

// disturbance: {omega: CHANNEL, u: CHANNEL, tau: CHANNEL (3D only), seed}, CHANNEL =
// {bias, amplitude, frequency, phase, random, random_period}; every part optional and
// bounded (agent/control/input_disturbance.h).
void ReadDisturbance(Diagnostics& diag, MapReader& root, Scenario* sc) {
  const YAML::Node node = root.Child("disturbance");
  if (!node) return;
  MapReader m(diag, node, "disturbance");
  if (!m.valid()) return;
  InputDisturbance& d = sc->disturbance;
  if (const YAML::Node seed = m.Child("seed")) {
    long value = 0;
    if (!seed.IsScalar() || !ParseLongText(seed.Scalar(), &value) || value < 0) {
      diag.Report(seed,
                  "disturbance.seed = " + MapReader::Text(seed) + ": must be an integer >= 0");
    } else {
      d.seed = static_cast<std::uint64_t>(value);
    }
  }
  for (const std::string name : {"omega", "u", "tau"}) {
    const YAML::Node ch = m.Child(name);
    if (!ch) continue;
    if (name == "tau" && sc->model != AgentModel::k3D) {
      diag.Report(ch, "disturbance.tau: only for model 3d (a 2D agent has no climb rate)");
      continue;
    }
    MapReader r(diag, ch, m.Key(name));
    if (!r.valid()) continue;
    ChannelDisturbance& c = name == "omega" ? d.omega : name == "u" ? d.u : d.tau;
    c.bias = r.Number("bias", 0.0, Rule::kFinite);
    c.amplitude = r.Number("amplitude", 0.0, Rule::kFinite);
    c.frequency = r.Number("frequency", 0.0, Rule::kFinite);
    c.phase = r.Angle("phase", 0.0);
    c.random = r.Number("random", 0.0, Rule::kNonNegative);
    c.random_period = r.Number("random_period", c.random_period, Rule::kPositive);
  }
}

// agents: a list of {x, y, theta, v}, or {generate: {count, center, radius, speed, seed}}
// for large swarms: positions uniform in the disc, headings uniform, one speed; seeded,
// so every process of a run derives the same initial states. `agent_count` (the -n of the
// process shells) overrides the generated count and must match a list's length.
void ReadAgents(Diagnostics& diag, MapReader& root, std::optional<int> agent_count, Scenario* sc) {
  const YAML::Node agents = root.Child("agents");
  const std::string rule = ": must be a non-empty list of {x, y, theta, v} or {generate: {...}}";
  if (!agents) {
    root.Missing("agents", "a list of {x, y, theta, v} or {generate: {...}}");
    return;
  }
  const bool three_d = sc->model == AgentModel::k3D;
  if (agents.IsMap() && agents["generate"]) {
    if (three_d) {
      diag.Report(agents["generate"],
                  "agents.generate: only for model 2d (list the 3D agents as {x, y, z, theta, "
                  "phi, v})");
      return;
    }
    MapReader outer(diag, agents, "agents");
    MapReader g(diag, outer.Child("generate"), "agents.generate");
    if (!g.valid()) return;
    const YAML::Node count_node = g.Child("count");
    int count = g.PositiveInteger("count", 0);
    if (!count_node) g.Missing("count", "an integer >= 1");
    if (count > static_cast<int>(kMaxScenarioAgents)) {
      diag.Report(count_node, "agents.generate.count = " + MapReader::Text(count_node) +
                                  ": must be at most " + std::to_string(kMaxScenarioAgents));
      count = 0;
    }
    Eigen::Vector2d center = Eigen::Vector2d::Zero();
    if (const YAML::Node c = g.Child("center")) {
      if (!c.IsSequence() || c.size() != 2) {
        diag.Report(c, "agents.generate.center = " + MapReader::Text(c) + ": must be [x, y]");
      } else {
        center.x() =
            MapReader::CheckNumber(diag, c[0], "agents.generate.center[0]", Rule::kFinite, false);
        center.y() =
            MapReader::CheckNumber(diag, c[1], "agents.generate.center[1]", Rule::kFinite, false);
      }
    }
    const double radius = g.Number("radius", std::nullopt, Rule::kPositive);
    const double speed = g.Number("speed", std::nullopt, Rule::kFinite);
    const int seed = g.PositiveInteger("seed", 1);
    if (agent_count) count = *agent_count;
    std::mt19937_64 rng(static_cast<std::uint64_t>(seed));
    std::uniform_real_distribution<double> unit(0.0, 1.0);
    for (int i = 0; i < count; ++i) {
      const double r = radius * std::sqrt(unit(rng));
      const double a = kTwoPi * unit(rng);
      const double heading = WrapAngle(kTwoPi * unit(rng));
      sc->agents.push_back(
          {center.x() + r * std::cos(a), center.y() + r * std::sin(a), heading, speed});
    }
    return;
  }
  if (!agents.IsSequence() || agents.size() == 0) {
    diag.Report(agents,
                "agents = " + MapReader::Text(agents) +
                    (three_d ? ": must be a non-empty list of {x, y, z, theta, phi, v}" : rule));
    return;
  }
  if (agent_count && static_cast<std::size_t>(*agent_count) != agents.size()) {
    diag.Report(agents, "agents: lists " + std::to_string(agents.size()) + " agents but " +
                            std::to_string(*agent_count) +
                            " were asked for (-n); use agents.generate to vary the count");
    return;
  }
  for (std::size_t i = 0; i < agents.size() && three_d; ++i) {
    MapReader a(diag, agents[i], "agents[" + std::to_string(i) + "]");
    if (!a.valid()) continue;
    Unicycle3DState z;
    z.x = a.Number("x", std::nullopt, Rule::kFinite);
    z.y = a.Number("y", std::nullopt, Rule::kFinite);
    z.z = a.Number("z", std::nullopt, Rule::kFinite);
    z.theta = a.Angle("theta", std::nullopt);
    const std::size_t before = diag.count();
    z.phi = a.Angle("phi", 0.0);
    // |phi| = pi/2 is the climb singularity of eq. 2.13 (det A = v^2 cos(phi)).
    if (diag.count() == before && !(std::abs(z.phi) < kPi / 2)) {
      diag.Report(a.Child("phi"), a.Key("phi") + " = " + MapReader::Text(a.Child("phi")) +
                                      ": must lie in (-pi/2, pi/2) (the climb angle)");
    }
    z.v = a.Number("v", std::nullopt, Rule::kFinite);
    sc->agents_3d.push_back(z);
  }
  for (std::size_t i = 0; i < agents.size() && !three_d; ++i) {
    MapReader a(diag, agents[i], "agents[" + std::to_string(i) + "]");
    if (!a.valid()) continue;
    UnicycleState z;
    z.x = a.Number("x", std::nullopt, Rule::kFinite);
    z.y = a.Number("y", std::nullopt, Rule::kFinite);
    z.theta = a.Angle("theta", std::nullopt);
    z.v = a.Number("v", std::nullopt, Rule::kFinite);
    sc->agents.push_back(z);
  }
}

// faults: [{t, kill | restart | stop: "agent K" | leader | coordinator, for: S (stop only)}]:
// what the launcher injects into a realtime run (scripts/swarm); scored in its summary.
void ReadFaults(Diagnostics& diag, MapReader& root, int agent_count, Scenario* sc) {
  const YAML::Node faults = root.Child("faults");
  if (!faults) return;
  if (!faults.IsSequence()) {
    diag.Report(faults,
                "faults: must be a list of {t, kill | restart | stop: agent K | leader | "
                "coordinator}");
    return;
  }
  double previous = 0.0;
  for (std::size_t i = 0; i < faults.size(); ++i) {
    const std::string key = "faults[" + std::to_string(i) + "]";
    MapReader r(diag, faults[i], key);
    if (!r.valid()) continue;
    const std::size_t before = diag.count();
    FaultSpec f;
    f.t = r.Number("t", std::nullopt, Rule::kFinite);
    if (diag.count() == before && (f.t < previous || f.t < 0.0 || f.t >= sc->duration)) {
      diag.Report(r.Child("t"), key + ".t = " + MapReader::Text(r.Child("t")) +
                                    ": must not decrease and lie in [0, duration)");
    }
    previous = std::max(previous, f.t);
    std::vector<std::pair<FaultSpec::Action, const char*>> given;
    for (auto [action, name] : {std::pair{FaultSpec::Action::kKill, "kill"},
                                std::pair{FaultSpec::Action::kRestart, "restart"},
                                std::pair{FaultSpec::Action::kStop, "stop"}}) {
      if (r.Has(name)) given.emplace_back(action, name);
    }
    if (given.size() != 1) {
      diag.Report(faults[i], key + ": must have exactly one of kill, restart, stop (it has " +
                                 std::to_string(given.size()) + ")");
      r.Has("for");  // one message for the item, not its `for` too
      continue;
    }
    f.action = given[0].first;
    const std::string target = r.String(given[0].second, std::nullopt);
    const std::string where = r.Key(given[0].second) + " = " + target;
    long id = 0;
    if (target == "leader") {
      f.target = FaultSpec::Target::kLeader;
    } else if (target == "coordinator") {
      f.target = FaultSpec::Target::kCoordinator;
      if (f.action == FaultSpec::Action::kStop) {
        diag.Report(r.Child(given[0].second),
                    where +
                        ": the coordinator is killed and restarted, not stopped (its "
                        "recording would lose the stop's samples with no mark of it)");
      }
    } else if (target.rfind("agent ", 0) == 0 && ParseLongText(target.substr(6), &id) && id >= 1 &&
               id <= agent_count) {
      f.target = FaultSpec::Target::kAgent;
      f.agent = static_cast<int>(id);
    } else if (!target.empty()) {
      diag.Report(r.Child(given[0].second),
                  where + ": must be `leader`, `coordinator` or `agent K` with K in 1.." +
                      std::to_string(agent_count));
    }
    if (f.action == FaultSpec::Action::kStop) {
      f.for_s = r.Number("for", std::nullopt, Rule::kPositive);
    } else if (r.Has("for")) {
      diag.Report(r.Child("for"), r.Key("for") +
                                      ": only a stop lasts (kill and restart are "
                                      "instants)");
    }
    sc->faults.push_back(f);
  }
}

Scenario ReadScenario(Diagnostics& diag, const YAML::Node& doc, std::optional<int> agent_count) {
  Scenario sc;
  MapReader root(diag, doc, "");
  if (!root.valid()) diag.ThrowIfAny();
  sc.name = root.String("name", std::nullopt);
  // The model decides which keys the other sections accept: read it first.
  const std::string model = root.String("model", std::string("2d"));
  if (model == "3d") {
    sc.model = AgentModel::k3D;
  } else if (model != "2d") {
    diag.Report(root.Child("model"), "model = " + model + ": must be 2d or 3d");
    diag.ThrowIfAny();  // every other section's keys depend on the model
  }
  const std::size_t before_times = diag.count();
  sc.dt = root.Number("dt", 0.01, Rule::kPositive);
  sc.duration = root.Number("duration", std::nullopt, Rule::kPositive);
  // Reshape times are checked against dt and duration only when those are valid, so one
  // bad value gives one message.
  const bool times_ok = diag.count() == before_times;
  if (times_ok && sc.dt > sc.duration) {
    diag.Report(root.Child("dt"), "dt = " + MapReader::Text(root.Child("dt")) +
                                      ": must be <= duration (" +
                                      MapReader::Text(root.Child("duration")) + ")");
  }
  sc.record_every = root.PositiveInteger("record_every", 1);
  sc.tolerance = root.Number("tolerance", 1e-3, Rule::kPositive);
  if (root.Has("on_agent_loss")) {
    const std::string policy = root.String("on_agent_loss", std::nullopt);
    if (auto p = AgentLossPolicyFromName(policy)) {
      sc.on_agent_loss = *p;
    } else {
      diag.Report(root.Child("on_agent_loss"),
                  "on_agent_loss = " + policy +
                      ": must be keep (survivors keep their slots) or respace (the formation "
                      "re-planned for the survivors)");
    }
  }
  if (sc.dt > 0.0 && sc.duration > 0.0 && sc.duration / sc.dt > 1e9) {
    diag.Report(root.Child("duration"), "duration / dt = " + std::to_string(sc.duration / sc.dt) +
                                            ": must be at most 1e9 ticks");
  }
  ReadController(diag, root, &sc);
  ReadDisturbance(diag, root, &sc);
  if (diag.ok()) {
    if (auto broken = CheckRobustBound(sc)) Report(diag, root.node(), *broken);
  }
  const bool surveillance = root.Has("surveillance");
  if (surveillance && sc.model == AgentModel::k3D) {
    diag.Report(root.Child("surveillance"),
                "surveillance: needs model 2d (the UAVs fly at a fixed altitude, chapter IV)");
    diag.ThrowIfAny();
  }
  if (surveillance) {
    ReadSurveillance(diag, root, agent_count, &sc);
    // Without slots (the section was refused) an agents list has nothing to match.
    if (root.Has("agents") && !sc.formation.slots.empty()) {
      ReadAgents(diag, root, static_cast<int>(sc.formation.slots.size()), &sc);
    }
  } else {
    ReadLeader(diag, root, &sc);
    ReadAgents(diag, root, agent_count, &sc);
  }
  const int n = static_cast<int>(sc.AgentCount());

  const YAML::Node formation = root.Child("formation");
  if (surveillance) {
  } else if (!formation) {
    root.Missing("formation", "a formation name or {name, slots}");
  } else if (n > 0) {
    if (auto f = ReadFormation(diag, formation, "formation", n, sc.model)) sc.formation = *f;
  }

  if (diag.ok()) {
    if (auto broken = CheckGuidanceFeasible(sc)) Report(diag, root.node(), *broken);
  }

  // assignment: fixed | min_travel (coordinator/plan/slot_assignment.h), for the reshapes.
  if (const YAML::Node a = root.Child("assignment")) {
    const std::optional<AssignmentPolicy> policy =
        a.IsScalar() ? ParseAssignmentPolicy(a.Scalar()) : std::nullopt;
    if (policy) {
      sc.assignment = *policy;
    } else {
      diag.Report(a, "assignment = " + MapReader::Text(a) +
                         ": must be fixed (agent i takes slot i) or min_travel (least total "
                         "squared travel from the current slots)" +
                         (a.IsScalar() ? DidYouMean(a.Scalar(), AssignmentPolicyNames()) : ""));
    }
  }

  if (const YAML::Node reshapes = root.Child("reshapes")) {
    if (!reshapes.IsSequence()) {
      diag.Report(reshapes, "reshapes: must be a list of {t, formation}");
    } else {
      long previous_tick = 0;
      for (std::size_t i = 0; i < reshapes.size(); ++i) {
        const std::string key = "reshapes[" + std::to_string(i) + "]";
        MapReader r(diag, reshapes[i], key);
        if (!r.valid()) continue;
        FormationChange change;
        const std::size_t before = diag.count();
        change.t = r.Number("t", std::nullopt, Rule::kFinite);
        if (diag.count() == before && times_ok) {
          const double ticks = change.t / sc.dt;
          const long tick = std::lround(ticks);
          const std::string where = key + ".t = " + MapReader::Text(r.Child("t"));
          if (std::abs(ticks - static_cast<double>(tick)) > 1e-6) {
            diag.Report(r.Child("t"), where + ": must be a multiple of dt (" +
                                          MapReader::Text(root.Child("dt")) +
                                          "); formations change on a tick");
          } else if (tick <= previous_tick || change.t >= sc.duration) {
            diag.Report(r.Child("t"), where + ": must increase and lie in (0, duration)");
          }
          previous_tick = std::max(previous_tick, tick);
        }
        const YAML::Node f = r.Child("formation");
        if (!f) {
          r.Missing("formation", "a formation name or {name, slots}");
        } else if (n > 0) {
          if (auto parsed = ReadFormation(diag, f, key + ".formation", n, sc.model)) {
            change.formation = *parsed;
            sc.reshapes.push_back(change);
          }
        }
      }
    }
  }
  ReadFaults(diag, root, n, &sc);
  return sc;
}

}  // namespace

Scenario ParseScenario(const std::string& yaml_text, const std::string& source,
                       std::optional<int> agent_count) {
  Diagnostics diag(source);
  if (agent_count && (*agent_count < 1 || *agent_count > static_cast<int>(kMaxScenarioAgents))) {
    throw ConfigError({source + ": agent count " + std::to_string(*agent_count) +
                       " (-n): must be in [1, " + std::to_string(kMaxScenarioAgents) + "]"});
  }
  const YAML::Node doc = LoadYaml(diag, yaml_text);
  Scenario sc = ReadScenario(diag, doc, agent_count);
  diag.ThrowIfAny();
  return sc;
}

Scenario LoadScenarioFile(const std::string& path, std::optional<int> agent_count) {
  return ParseScenario(ReadFile(path), path, agent_count);
}

Formation ParseFormation(const std::string& yaml_text, const std::string& source, int agent_count,
                         AgentModel model) {
  Diagnostics diag(source);
  const YAML::Node doc = LoadYaml(diag, yaml_text);
  std::optional<Formation> f = ReadFormation(diag, doc, "formation", agent_count, model);
  diag.ThrowIfAny();
  if (!f) throw ConfigError({source + ": no formation"});
  return *f;
}

Formation LoadFormationFile(const std::string& path, int agent_count, AgentModel model) {
  return ParseFormation(ReadFile(path), path, agent_count, model);
}

}  // namespace swarm
