#include "config/scenario/scenario_loader.h"

#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include "agent/control/geometry.h"
#include "agent/control/number_text.h"
#include "tests/support/test_support.h"

namespace swarm {
namespace {

using Msgs = std::vector<std::string>;

// A valid minimal scenario. Line numbers matter: the expected messages below name them.
//  1 name           6 controller       11 position      16 frame        21 formation
//  2 dt             7   gains          12 path_heading  17 agents
//  3 duration       8     distance     13 speed         18   agent 0
//  4 record_every   9     angle        14 frame_angle   19   agent 1
//  5 tolerance     10 leader           15 vl2_distance  20   agent 2
const std::string kAgents =
    "agents:\n"
    "  - {x: 10, y: 0, theta: 0, v: 1}\n"
    "  - {x: 0, y: 10, theta: pi/2, v: 1}\n"
    "  - {x: -10, y: 0, theta: -pi, v: 1}\n";
const std::string kMini =
    "name: mini\n"
    "dt: 0.01\n"
    "duration: 10\n"
    "record_every: 1\n"
    "tolerance: 0.001\n"
    "controller:\n"
    "  gains:\n"
    "    distance: {lambda: 0.5, gamma: 0.4}\n"
    "    angle: {lambda: 0.7, gamma: 0.6}\n"
    "leader:\n"
    "  position: [0, 0]\n"
    "  path_heading: 0\n"
    "  speed: 1\n"
    "  frame_angle: 0\n"
    "  vl2_distance: 10\n"
    "  frame: {mode: vl2_speed, vl2_speed: 2}\n" +
    kAgents + "formation: polygon\n";

using swarm::test_support::TempDir;
using swarm::test_support::With;

// The messages of the ConfigError that parsing `yaml` throws (a failure if none).
Msgs ErrorsOf(const std::string& yaml, const std::string& source = "mini.yaml") {
  try {
    ParseScenario(yaml, source);
  } catch (const ConfigError& e) {
    return e.messages();
  }
  ADD_FAILURE() << "no ConfigError for:\n" << yaml;
  return {};
}

Msgs FormationErrorsOf3D(const std::string& yaml, int agent_count) {
  try {
    ParseFormation(yaml, "f.yaml", agent_count, AgentModel::k3D);
  } catch (const ConfigError& e) {
    return e.messages();
  }
  ADD_FAILURE() << "no ConfigError for:\n" << yaml;
  return {};
}

Msgs FormationErrorsOf(const std::string& yaml, int agent_count) {
  try {
    ParseFormation(yaml, "f.yaml", agent_count);
  } catch (const ConfigError& e) {
    return e.messages();
  }
  ADD_FAILURE() << "no ConfigError for:\n" << yaml;
  return {};
}

// "src:L:C: rest" -> "rest"; the text unchanged when it has no location.
std::string WithoutLocation(const std::string& m) {
  const std::size_t first = m.find(": ");
  return first == std::string::npos ? m : m.substr(first + 2);
}

// ---------------------------------------------------------------- the shipped configs

TEST(ScenarioLoaderConfigs, Table1HexagonLoadsAsWritten) {
  const Scenario sc = LoadScenarioFile(test_support::ConfigPath("table1_hexagon.yaml"));
  EXPECT_EQ(sc.name, "table1_hexagon");
  EXPECT_DOUBLE_EQ(sc.dt, 0.001);
  EXPECT_DOUBLE_EQ(sc.duration, 60.0);
  EXPECT_EQ(sc.record_every, 20);
  EXPECT_DOUBLE_EQ(sc.tolerance, 1e-3);
  EXPECT_EQ(sc.TickCount(), 60000);

  EXPECT_DOUBLE_EQ(sc.controller.gains.distance.lambda, 0.5);
  EXPECT_DOUBLE_EQ(sc.controller.gains.distance.gamma, 0.4);
  EXPECT_DOUBLE_EQ(sc.controller.gains.angle.lambda, 0.5);
  EXPECT_DOUBLE_EQ(sc.controller.gains.angle.gamma, 0.4);
  // Not in the file: the defaults.
  const ControllerOptions defaults;
  EXPECT_DOUBLE_EQ(sc.controller.singular_speed, defaults.singular_speed);
  EXPECT_DOUBLE_EQ(sc.controller.fallback_omega_max, defaults.fallback_omega_max);

  EXPECT_DOUBLE_EQ(sc.leader_initial.position.x(), -10.0);
  EXPECT_DOUBLE_EQ(sc.leader_initial.position.y(), -20.0);
  EXPECT_DOUBLE_EQ(sc.leader_initial.path_heading, kPi / 2);
  EXPECT_DOUBLE_EQ(sc.leader_initial.speed, 1.0);
  EXPECT_DOUBLE_EQ(sc.leader_initial.frame_angle, 0.0);
  EXPECT_DOUBLE_EQ(sc.leader.vl2_distance, 10.0);
  EXPECT_DOUBLE_EQ(sc.leader.path_rate.offset, 0.0);
  EXPECT_DOUBLE_EQ(sc.leader.path_rate.amplitude, -0.2);
  EXPECT_DOUBLE_EQ(sc.leader.path_rate.frequency, 0.1);
  EXPECT_DOUBLE_EQ(sc.leader.path_rate.phase, 0.0);
  EXPECT_DOUBLE_EQ(sc.leader.speed_rate.offset, 0.0);
  EXPECT_DOUBLE_EQ(sc.leader.speed_rate.amplitude, 0.0);
  EXPECT_EQ(sc.leader.frame_mode, FrameMode::kVl2Speed);
  EXPECT_DOUBLE_EQ(sc.leader.vl2_speed, 2.0);

  ASSERT_EQ(sc.agents.size(), 6u);
  const double x[] = {23, 10, -13, 12, 4, 32};
  const double y[] = {-32, -48, -56, -56, -37, -48};
  const double theta[] = {1.2, -kPi, 1.2, -0.7, 0.6, 2.2};
  for (std::size_t i = 0; i < 6; ++i) {
    SCOPED_TRACE("agent " + std::to_string(i + 1));
    EXPECT_DOUBLE_EQ(sc.agents[i].x, x[i]);
    EXPECT_DOUBLE_EQ(sc.agents[i].y, y[i]);
    EXPECT_DOUBLE_EQ(sc.agents[i].theta, theta[i]);
    EXPECT_DOUBLE_EQ(sc.agents[i].v, 10.0);
  }
  EXPECT_EQ(sc.agents[1].theta, -kPi);  // agent 2: "-pi" exactly

  EXPECT_EQ(sc.formation.name, "hexagon");
  ASSERT_EQ(sc.formation.slots.size(), 6u);
  const Formation hex = HexagonFormation();
  for (std::size_t i = 0; i < 6; ++i) {
    EXPECT_DOUBLE_EQ(sc.formation.slots[i].d, hex.slots[i].d);
    EXPECT_DOUBLE_EQ(sc.formation.slots[i].alpha, hex.slots[i].alpha);
  }
  EXPECT_TRUE(sc.reshapes.empty());
}

TEST(ScenarioLoaderConfigs, Table3TransformationLoadsAsWritten) {
  const Scenario sc = LoadScenarioFile(test_support::ConfigPath("table3_transformation.yaml"));
  EXPECT_EQ(sc.name, "table3_transformation");
  EXPECT_DOUBLE_EQ(sc.dt, 0.001);
  EXPECT_DOUBLE_EQ(sc.duration, 80.0);
  EXPECT_EQ(sc.record_every, 20);
  EXPECT_DOUBLE_EQ(sc.tolerance, 1e-3);
  EXPECT_DOUBLE_EQ(sc.controller.gains.distance.lambda, 0.7);
  EXPECT_DOUBLE_EQ(sc.controller.gains.distance.gamma, 0.6);
  EXPECT_DOUBLE_EQ(sc.controller.gains.angle.lambda, 0.7);
  EXPECT_DOUBLE_EQ(sc.controller.gains.angle.gamma, 0.6);
  EXPECT_EQ(sc.leader.frame_mode, FrameMode::kVl2Speed);
  EXPECT_DOUBLE_EQ(sc.leader.vl2_speed, 2.0);

  ASSERT_EQ(sc.agents.size(), 6u);
  const double x[] = {11, 10, -13, 12, 4, 32};
  const double y[] = {-32, -48, -56, -56, -37, -48};
  const double theta[] = {0.2, -kPi, 1.2, -0.7, -kPi / 2, 2.2};
  for (std::size_t i = 0; i < 6; ++i) {
    SCOPED_TRACE("agent " + std::to_string(i + 1));
    EXPECT_DOUBLE_EQ(sc.agents[i].x, x[i]);
    EXPECT_DOUBLE_EQ(sc.agents[i].y, y[i]);
    EXPECT_DOUBLE_EQ(sc.agents[i].theta, theta[i]);
    EXPECT_DOUBLE_EQ(sc.agents[i].v, static_cast<double>(i + 1));
  }

  EXPECT_EQ(sc.formation.name, "hexagon");
  ASSERT_EQ(sc.reshapes.size(), 2u);
  EXPECT_DOUBLE_EQ(sc.reshapes[0].t, 20.0);
  EXPECT_EQ(sc.reshapes[0].formation.name, "line");
  EXPECT_EQ(sc.reshapes[0].formation.slots.size(), 6u);
  EXPECT_DOUBLE_EQ(sc.reshapes[0].formation.slots[2].d, 15.0);
  EXPECT_DOUBLE_EQ(sc.reshapes[0].formation.slots[3].alpha, kPi);
  EXPECT_DOUBLE_EQ(sc.reshapes[1].t, 50.0);
  EXPECT_EQ(sc.reshapes[1].formation.name, "triangle");
  EXPECT_DOUBLE_EQ(sc.reshapes[1].formation.slots[1].d, 7.5);
  EXPECT_DOUBLE_EQ(sc.reshapes[1].formation.slots[4].alpha, -2 * kPi / 3);
  EXPECT_EQ(sc.TickOf(sc.reshapes[0].t), 20000);
  EXPECT_EQ(sc.TickOf(sc.reshapes[1].t), 50000);
}

TEST(ScenarioLoaderConfigs, MissingFileNamesThePath) {
  const std::string path = "/nonexistent/dir/scenario.yaml";
  try {
    LoadScenarioFile(path);
    FAIL() << "no ConfigError";
  } catch (const ConfigError& e) {
    EXPECT_EQ(e.messages(), (Msgs{"/nonexistent/dir/scenario.yaml: cannot open file"}));
  }
}

// ---------------------------------------------------------------- angles

TEST(ParseAngleText, AcceptedForms) {
  struct Case {
    const char* text;
    double value;
  };
  const Case cases[] = {
      {"pi", kPi},
      {"-pi", -kPi},
      {"+pi", kPi},
      {"pi/2", kPi / 2},
      {"-pi/2", -kPi / 2},
      {"-5pi/6", -5 * kPi / 6},
      {"5pi/6", 5 * kPi / 6},
      {"5*pi/6", 5 * kPi / 6},
      {"5 * pi / 6", 5 * kPi / 6},
      {"0.25pi", 0.25 * kPi},
      {"2pi", 2 * kPi},
      {"1.5", 1.5},
      {"-0.7", -0.7},
      {"0", 0.0},
      {"1e-3", 1e-3},
      {"pi/0.5", 2 * kPi},
      {"-0.5*pi", -kPi / 2},
      {"1e1pi", 10 * kPi},
  };
  for (const Case& c : cases) {
    double v = 12345.0;
    EXPECT_TRUE(ParseAngleText(c.text, &v)) << c.text;
    EXPECT_DOUBLE_EQ(v, c.value) << c.text;
  }
}

TEST(ParseAngleText, RejectedForms) {
  for (const char* text :
       {"",       "p",    "pie",   "pi pi", "pi/",    "pi/0",   "pi/x",  "2pi3",
        "pi/2/3", "--pi", "+-pi",  "deg90", "90deg",  "1.5.2",  "abc",   "pi*2",
        "5pi6",   "/2",   "nanpi", "infpi", "pi/inf", "pi/nan", "pi/-2", "pi/+2"}) {
    double v = 12345.0;
    EXPECT_FALSE(ParseAngleText(text, &v)) << "'" << text << "'";
  }
}

// ---------------------------------------------------------------- valid variants

TEST(ScenarioLoaderValid, MinimalScenarioLoads) {
  const Scenario sc = ParseScenario(kMini, "mini.yaml");
  EXPECT_EQ(sc.name, "mini");
  EXPECT_DOUBLE_EQ(sc.dt, 0.01);
  EXPECT_EQ(sc.TickCount(), 1000);
  ASSERT_EQ(sc.agents.size(), 3u);
  EXPECT_DOUBLE_EQ(sc.agents[1].theta, kPi / 2);
  EXPECT_DOUBLE_EQ(sc.agents[2].theta, -kPi);
  EXPECT_EQ(sc.formation.name, "polygon");
  ASSERT_EQ(sc.formation.slots.size(), 3u);
  EXPECT_DOUBLE_EQ(sc.formation.slots[1].alpha, 2 * kPi / 3);
}

TEST(ScenarioLoaderValid, DefaultsApplyWhenOptionalKeysAreAbsent) {
  std::string text = With(kMini, "dt: 0.01\n", "");
  text = With(text, "record_every: 1\n", "");
  text = With(text, "tolerance: 0.001\n", "");
  text = With(text,
              "controller:\n  gains:\n    distance: {lambda: 0.5, gamma: 0.4}\n"
              "    angle: {lambda: 0.7, gamma: 0.6}\n",
              "");
  text = With(text, "  frame_angle: 0\n", "");
  const Scenario sc = ParseScenario(text, "mini.yaml");
  const Scenario defaults;
  EXPECT_DOUBLE_EQ(sc.dt, defaults.dt);
  EXPECT_EQ(sc.record_every, 1);
  EXPECT_DOUBLE_EQ(sc.tolerance, defaults.tolerance);
  EXPECT_DOUBLE_EQ(sc.controller.gains.distance.lambda, 0.5);
  EXPECT_DOUBLE_EQ(sc.controller.gains.distance.gamma, 0.4);
  EXPECT_DOUBLE_EQ(sc.leader_initial.frame_angle, 0.0);
}

TEST(ScenarioLoaderValid, FrameModesFollowPathAndRate) {
  {
    const Scenario sc = ParseScenario(
        With(kMini, "frame: {mode: vl2_speed, vl2_speed: 2}", "frame: {mode: follow_path}"),
        "mini.yaml");
    EXPECT_EQ(sc.leader.frame_mode, FrameMode::kFollowPath);
  }
  {
    const Scenario sc = ParseScenario(
        With(kMini, "frame: {mode: vl2_speed, vl2_speed: 2}", "frame: {mode: rate, rate: 0.1}"),
        "mini.yaml");
    EXPECT_EQ(sc.leader.frame_mode, FrameMode::kRate);
    EXPECT_DOUBLE_EQ(sc.leader.frame_rate.offset, 0.1);
    EXPECT_DOUBLE_EQ(sc.leader.frame_rate.amplitude, 0.0);
  }
  {
    const Scenario sc =
        ParseScenario(With(kMini, "frame: {mode: vl2_speed, vl2_speed: 2}",
                           "frame: {mode: rate, rate: {offset: 0.1, amplitude: 0.2, frequency: 3, "
                           "phase: pi/4}}"),
                      "mini.yaml");
    EXPECT_DOUBLE_EQ(sc.leader.frame_rate.offset, 0.1);
    EXPECT_DOUBLE_EQ(sc.leader.frame_rate.amplitude, 0.2);
    EXPECT_DOUBLE_EQ(sc.leader.frame_rate.frequency, 3.0);
    EXPECT_DOUBLE_EQ(sc.leader.frame_rate.phase, kPi / 4);
  }
}

TEST(ScenarioLoaderValid, CustomFormationAndReshapes) {
  const std::string text =
      With(kMini, "formation: polygon\n",
           "formation:\n"
           "  name: tri\n"
           "  slots:\n"
           "    - {d: 5, alpha: 0}\n"
           "    - {d: 5, alpha: 2pi/3}\n"
           "    - {d: 6, alpha: -2pi/3}\n"
           "reshapes:\n"
           "  - {t: 2, formation: polygon}\n"
           "  - {t: 5.5, formation: {shape: polygon, radius: 4, phase: pi}}\n");
  const Scenario sc = ParseScenario(text, "mini.yaml");
  EXPECT_EQ(sc.formation.name, "tri");
  ASSERT_EQ(sc.formation.slots.size(), 3u);
  EXPECT_DOUBLE_EQ(sc.formation.slots[2].d, 6.0);
  EXPECT_DOUBLE_EQ(sc.formation.slots[2].alpha, -2 * kPi / 3);
  ASSERT_EQ(sc.reshapes.size(), 2u);
  EXPECT_DOUBLE_EQ(sc.reshapes[0].t, 2.0);
  EXPECT_EQ(sc.reshapes[0].formation.name, "polygon");
  EXPECT_DOUBLE_EQ(sc.reshapes[0].formation.slots[0].d, 10.0);
  EXPECT_DOUBLE_EQ(sc.reshapes[1].t, 5.5);
  ASSERT_EQ(sc.reshapes[1].formation.slots.size(), 3u);
  EXPECT_DOUBLE_EQ(sc.reshapes[1].formation.slots[0].d, 4.0);
  EXPECT_DOUBLE_EQ(sc.reshapes[1].formation.slots[0].alpha, kPi);
}

TEST(ScenarioLoaderValid, SpeedRateWithOnlyFrequencyIsZeroWithVl2Speed) {
  const Scenario sc = ParseScenario(
      With(kMini, "  vl2_distance: 10\n", "  vl2_distance: 10\n  speed_rate: {frequency: 1}\n"),
      "mini.yaml");
  EXPECT_EQ(sc.leader.frame_mode, FrameMode::kVl2Speed);
}

TEST(ScenarioLoaderValid, AssignmentDefaultsToFixedAndReadsMinTravel) {
  EXPECT_EQ(ParseScenario(kMini, "mini.yaml").assignment, AssignmentPolicy::kFixed);
  EXPECT_EQ(ParseScenario(kMini + "assignment: fixed\n", "mini.yaml").assignment,
            AssignmentPolicy::kFixed);
  EXPECT_EQ(ParseScenario(kMini + "assignment: min_travel\n", "mini.yaml").assignment,
            AssignmentPolicy::kMinTravel);
}

TEST(ScenarioLoaderValid, LawDefaultsToHoldAndReadsContinuous) {
  EXPECT_EQ(ParseScenario(kMini, "mini.yaml").controller.law, ControlLaw::kHold);
  const std::string continuous = With(kMini, "controller:\n", "controller:\n  law: continuous\n");
  EXPECT_EQ(ParseScenario(continuous, "mini.yaml").controller.law, ControlLaw::kContinuous);
  const std::string hold = With(kMini, "controller:\n", "controller:\n  law: hold\n");
  EXPECT_EQ(ParseScenario(hold, "mini.yaml").controller.law, ControlLaw::kHold);
}

// ---------------------------------------------------------------- one test per rule

TEST(ScenarioLoaderRules, LawMustBeHoldOrContinuous) {
  const std::string rule =
      ": must be hold (the law designed for the sample-and-hold) or continuous (eq. 2.9 / 2.16 "
      "evaluated at each tick and held)";
  EXPECT_EQ(
      ErrorsOf(With(kMini, "controller:\n", "controller:\n  law: continous\n")),
      (Msgs{"mini.yaml:7:8: controller.law = continous" + rule + "; did you mean 'continuous'?"}));
  EXPECT_EQ(ErrorsOf(With(kMini, "controller:\n", "controller:\n  law: [hold]\n")),
            (Msgs{"mini.yaml:7:8: controller.law = [...]" + rule}));
}

TEST(ScenarioLoaderRules, MissingRequiredKey) {
  EXPECT_EQ(ErrorsOf(With(kMini, "duration: 10\n", "")),
            (Msgs{"mini.yaml:1:1: duration: is required (a number)"}));
  EXPECT_EQ(ErrorsOf(With(kMini, "name: mini\n", "")),
            (Msgs{"mini.yaml:1:1: name: is required (a string)"}));
  // Nested: reported at the enclosing mapping.
  EXPECT_EQ(ErrorsOf(With(kMini, "  speed: 1\n", "")),
            (Msgs{"mini.yaml:11:3: leader.speed: is required (a number)"}));
  EXPECT_EQ(ErrorsOf(With(kMini, "{x: 0, y: 10, theta: pi/2, v: 1}", "{x: 0, y: 10, v: 1}")),
            (Msgs{"mini.yaml:19:5: agents[1].theta: is required (an angle)"}));
  EXPECT_EQ(ErrorsOf(With(kMini, "formation: polygon\n", "")),
            (Msgs{"mini.yaml:1:1: formation: is required (a formation name or {name, slots})"}));
  EXPECT_EQ(ErrorsOf(With(kMini, "  frame: {mode: vl2_speed, vl2_speed: 2}\n", "")),
            (Msgs{"mini.yaml:11:3: leader.frame: is required "
                  "({mode: follow_path | rate | vl2_speed})"}));
}

TEST(ScenarioLoaderRules, UnknownKey) {
  // A typo of an optional key: only the unknown key.
  EXPECT_EQ(ErrorsOf(With(kMini, "tolerance: 0.001", "tolerence: 0.001")),
            (Msgs{"mini.yaml:5:1: tolerence: unknown key; did you mean 'tolerance'?"}));
  EXPECT_EQ(ErrorsOf(With(kMini, "  frame_angle: 0", "  frame_angel: 0")),
            (Msgs{"mini.yaml:14:3: leader.frame_angel: unknown key; did you mean 'frame_angle'?"}));
  // A typo of a required key: missing and unknown.
  EXPECT_EQ(ErrorsOf(With(kMini, "theta: pi/2", "theat: pi/2")),
            (Msgs{"mini.yaml:19:5: agents[1].theta: is required (an angle)",
                  "mini.yaml:19:19: agents[1].theat: unknown key; did you mean 'theta'?"}));
  EXPECT_EQ(ErrorsOf(With(kMini, "    angle: {", "    angel: {")),
            (Msgs{"mini.yaml:9:5: controller.gains.angel: unknown key; did you mean 'angle'?"}));
  // Nothing near: no suggestion.
  EXPECT_EQ(ErrorsOf(With(kMini, "tolerance: 0.001", "colour: blue")),
            (Msgs{"mini.yaml:5:1: colour: unknown key"}));
}

TEST(ScenarioLoaderRules, AssignmentMustBeAPolicy) {
  const std::string rule =
      ": must be fixed (agent i takes slot i) or min_travel (least total squared travel from "
      "the current slots)";
  EXPECT_EQ(
      ErrorsOf(kMini + "assignment: min_travle\n"),
      (Msgs{"mini.yaml:22:13: assignment = min_travle" + rule + "; did you mean 'min_travel'?"}));
  EXPECT_EQ(ErrorsOf(kMini + "assignment: hungarian\n"),
            (Msgs{"mini.yaml:22:13: assignment = hungarian" + rule}));
  EXPECT_EQ(ErrorsOf(kMini + "assignment: [fixed]\n"),
            (Msgs{"mini.yaml:22:13: assignment = [...]" + rule}));
  // The key itself misspelt: the unknown-key machinery suggests it.
  EXPECT_EQ(ErrorsOf(kMini + "asignment: min_travel\n"),
            (Msgs{"mini.yaml:22:1: asignment: unknown key; did you mean 'assignment'?"}));
}

TEST(ScenarioLoaderRules, NotANumber) {
  EXPECT_EQ(ErrorsOf(With(kMini, "dt: 0.01", "dt: fast")),
            (Msgs{"mini.yaml:2:5: dt = fast: must be a number"}));
  EXPECT_EQ(ErrorsOf(With(kMini, "duration: 10", "duration: [10]")),
            (Msgs{"mini.yaml:3:11: duration = [...]: must be a number"}));
  EXPECT_EQ(ErrorsOf(With(kMini, "  speed: 1", "  speed: 1m/s")),
            (Msgs{"mini.yaml:13:10: leader.speed = 1m/s: must be a number"}));
  // Angles accept k*pi/m but nothing else.
  EXPECT_EQ(ErrorsOf(With(kMini, "theta: -pi", "theta: west")),
            (Msgs{"mini.yaml:20:27: agents[2].theta = west: must be an angle (a number or "
                  "k*pi/m)"}));
}

TEST(ScenarioLoaderRules, NaNIsRejected) {
  EXPECT_EQ(ErrorsOf(With(kMini, "dt: 0.01", "dt: .nan")),
            (Msgs{"mini.yaml:2:5: dt = .nan: must be finite"}));
  EXPECT_EQ(ErrorsOf(With(kMini, "  path_heading: 0", "  path_heading: .NaN")),
            (Msgs{"mini.yaml:12:17: leader.path_heading = .NaN: must be finite"}));
}

TEST(ScenarioLoaderRules, InfinityIsRejected) {
  EXPECT_EQ(ErrorsOf(With(kMini, "duration: 10", "duration: .inf")),
            (Msgs{"mini.yaml:3:11: duration = .inf: must be finite"}));
  EXPECT_EQ(ErrorsOf(With(kMini, "  speed: 1", "  speed: -.inf")),
            (Msgs{"mini.yaml:13:10: leader.speed = -.inf: must be finite"}));
  EXPECT_EQ(ErrorsOf(With(kMini, "tolerance: 0.001", "tolerance: 1e999")),
            (Msgs{"mini.yaml:5:12: tolerance = 1e999: must be finite"}));
}

TEST(ScenarioLoaderRules, DtMustBePositive) {
  EXPECT_EQ(ErrorsOf(With(kMini, "dt: 0.01", "dt: 0")),
            (Msgs{"mini.yaml:2:5: dt = 0: must be > 0"}));
  EXPECT_EQ(ErrorsOf(With(kMini, "dt: 0.01", "dt: -0.01")),
            (Msgs{"mini.yaml:2:5: dt = -0.01: must be > 0"}));
}

TEST(ScenarioLoaderRules, DurationMustBePositive) {
  EXPECT_EQ(ErrorsOf(With(kMini, "duration: 10", "duration: 0")),
            (Msgs{"mini.yaml:3:11: duration = 0: must be > 0"}));
  EXPECT_EQ(ErrorsOf(With(kMini, "duration: 10", "duration: -5")),
            (Msgs{"mini.yaml:3:11: duration = -5: must be > 0"}));
}

TEST(ScenarioLoaderRules, TickCountIsBounded) {
  EXPECT_EQ(ErrorsOf(With(kMini, "duration: 10", "duration: 1e8")),
            (Msgs{"mini.yaml:3:11: duration / dt = 10000000000.000000: must be at most 1e9 "
                  "ticks"}));
}

TEST(ScenarioLoaderRules, RecordEveryMustBeAPositiveInteger) {
  for (const char* bad : {"0", "-2", "1.5", "ten", "1e3", "[1]"}) {
    SCOPED_TRACE(bad);
    EXPECT_EQ(ErrorsOf(With(kMini, "record_every: 1", std::string("record_every: ") + bad)),
              (Msgs{std::string("mini.yaml:4:15: record_every = ") +
                    (std::string(bad) == "[1]" ? "[...]" : bad) + ": must be an integer >= 1"}));
  }
  EXPECT_EQ(ParseScenario(With(kMini, "record_every: 1", "record_every: 25"), "m").record_every,
            25);
}

TEST(ScenarioLoaderRules, ToleranceMustBePositive) {
  EXPECT_EQ(ErrorsOf(With(kMini, "tolerance: 0.001", "tolerance: 0")),
            (Msgs{"mini.yaml:5:12: tolerance = 0: must be > 0"}));
  EXPECT_EQ(ErrorsOf(With(kMini, "tolerance: 0.001", "tolerance: -1e-3")),
            (Msgs{"mini.yaml:5:12: tolerance = -1e-3: must be > 0"}));
}

TEST(ScenarioLoaderRules, GainsMustBePositive) {
  EXPECT_EQ(ErrorsOf(With(kMini, "{lambda: 0.5, gamma: 0.4}", "{lambda: 0, gamma: 0.4}")),
            (Msgs{"mini.yaml:8:24: controller.gains.distance.lambda = 0: must be > 0"}));
  EXPECT_EQ(ErrorsOf(With(kMini, "{lambda: 0.7, gamma: 0.6}", "{lambda: 0.7, gamma: -0.6}")),
            (Msgs{"mini.yaml:9:33: controller.gains.angle.gamma = -0.6: must be > 0"}));
}

TEST(ScenarioLoaderRules, OtherControllerOptionsMustBePositive) {
  EXPECT_EQ(ErrorsOf(With(kMini, "leader:\n", "  singular_speed: 0\nleader:\n")),
            (Msgs{"mini.yaml:10:19: controller.singular_speed = 0: must be > 0"}));
  EXPECT_EQ(ErrorsOf(With(kMini, "leader:\n", "  fallback_brake_gain: -1\nleader:\n")),
            (Msgs{"mini.yaml:10:24: controller.fallback_brake_gain = -1: must be > 0"}));
}

TEST(ScenarioLoaderRules, LambdaMustDifferFromGamma) {
  const std::string rule =
      ": lambda == gamma: must differ (the closed-loop poles -lambda, -gamma are distinct in "
      "eq. 2.9's analysis)";
  EXPECT_EQ(ErrorsOf(With(kMini, "{lambda: 0.5, gamma: 0.4}", "{lambda: 0.5, gamma: 0.5}")),
            (Msgs{"mini.yaml:8:15: controller.gains.distance" + rule}));
  // gamma alone equal to the default lambda (0.5).
  EXPECT_EQ(ErrorsOf(With(kMini, "{lambda: 0.7, gamma: 0.6}", "{gamma: 0.5}")),
            (Msgs{"mini.yaml:9:12: controller.gains.angle" + rule}));
}

TEST(ScenarioLoaderRules, LeaderPositionMustBeXY) {
  EXPECT_EQ(ErrorsOf(With(kMini, "position: [0, 0]", "position: [0, 0, 0]")),
            (Msgs{"mini.yaml:11:13: leader.position = [...]: must be [x, y]"}));
  EXPECT_EQ(ErrorsOf(With(kMini, "position: [0, 0]", "position: [0]")),
            (Msgs{"mini.yaml:11:13: leader.position = [...]: must be [x, y]"}));
  EXPECT_EQ(ErrorsOf(With(kMini, "position: [0, 0]", "position: 0")),
            (Msgs{"mini.yaml:11:13: leader.position = 0: must be [x, y]"}));
  EXPECT_EQ(ErrorsOf(With(kMini, "position: [0, 0]", "position: {x: 0, y: 0}")),
            (Msgs{"mini.yaml:11:13: leader.position = {...}: must be [x, y]"}));
  EXPECT_EQ(ErrorsOf(With(kMini, "position: [0, 0]", "position: [0, .nan]")),
            (Msgs{"mini.yaml:11:17: leader.position[1] = .nan: must be finite"}));
}

TEST(ScenarioLoaderRules, Vl2DistanceMustBePositive) {
  EXPECT_EQ(ErrorsOf(With(kMini, "vl2_distance: 10", "vl2_distance: 0")),
            (Msgs{"mini.yaml:15:17: leader.vl2_distance = 0: must be > 0"}));
  EXPECT_EQ(ErrorsOf(With(kMini, "vl2_distance: 10", "vl2_distance: -3")),
            (Msgs{"mini.yaml:15:17: leader.vl2_distance = -3: must be > 0"}));
}

TEST(ScenarioLoaderRules, FrameModeMustBeKnown) {
  EXPECT_EQ(ErrorsOf(With(kMini, "frame: {mode: vl2_speed, vl2_speed: 2}", "frame: {mode: spin}")),
            (Msgs{"mini.yaml:16:17: leader.frame.mode = spin: must be one of follow_path, rate, "
                  "vl2_speed"}));
  EXPECT_EQ(ErrorsOf(With(kMini, "frame: {mode: vl2_speed, vl2_speed: 2}", "frame: {}")),
            (Msgs{"mini.yaml:16:10: leader.frame.mode: is required (a string)"}));
}

TEST(ScenarioLoaderRules, Vl2SpeedMustExceedLeaderSpeed) {
  const std::string rule = ": must exceed |leader.speed| (VL2 cannot keep distance d_v otherwise)";
  EXPECT_EQ(ErrorsOf(With(kMini, "vl2_speed: 2}", "vl2_speed: 1}")),
            (Msgs{"mini.yaml:16:39: leader.frame.vl2_speed = 1" + rule}));
  // |speed|: a reversing leader at -3 m/s needs more than 3 m/s.
  EXPECT_EQ(ErrorsOf(With(kMini, "  speed: 1\n", "  speed: -3\n")),
            (Msgs{"mini.yaml:16:39: leader.frame.vl2_speed = 2" + rule}));
}

TEST(ScenarioLoaderRules, SpeedRateMustBeZeroWithVl2Speed) {
  const std::string rule =
      ": leader.speed_rate: must be 0 with frame.mode vl2_speed (the speed ratio would leave "
      "eq. 2.17's feasible set)";
  EXPECT_EQ(
      ErrorsOf(With(kMini, "  vl2_distance: 10\n", "  vl2_distance: 10\n  speed_rate: 0.1\n")),
      (Msgs{"mini.yaml:16:15" + rule}));
  EXPECT_EQ(ErrorsOf(With(kMini, "  vl2_distance: 10\n",
                          "  vl2_distance: 10\n  speed_rate: {amplitude: 0.1, frequency: 1}\n")),
            (Msgs{"mini.yaml:16:15" + rule}));
  // The same speed_rate is fine in the other modes.
  EXPECT_NO_THROW(ParseScenario(
      With(With(kMini, "  vl2_distance: 10\n", "  vl2_distance: 10\n  speed_rate: 0.1\n"),
           "frame: {mode: vl2_speed, vl2_speed: 2}", "frame: {mode: follow_path}"),
      "mini.yaml"));
}

TEST(ScenarioLoaderRules, AgentsMustBeANonEmptyList) {
  const std::string rule = ": must be a non-empty list of {x, y, theta, v} or {generate: {...}}";
  EXPECT_EQ(ErrorsOf(With(kMini, kAgents, "agents: []\n")),
            (Msgs{"mini.yaml:17:9: agents = [...]" + rule}));
  EXPECT_EQ(ErrorsOf(With(kMini, kAgents, "agents: 3\n")),
            (Msgs{"mini.yaml:17:9: agents = 3" + rule}));
  EXPECT_EQ(ErrorsOf(With(kMini, kAgents, "agents: {x: 1, y: 2, theta: 0, v: 1}\n")),
            (Msgs{"mini.yaml:17:9: agents = {...}" + rule}));
  EXPECT_EQ(
      ErrorsOf(With(kMini, kAgents, "")),
      (Msgs{
          "mini.yaml:1:1: agents: is required (a list of {x, y, theta, v} or {generate: {...}})"}));
}

TEST(ScenarioLoaderRules, AgentMustBeAMapping) {
  EXPECT_EQ(ErrorsOf(With(kMini, "{x: 10, y: 0, theta: 0, v: 1}", "[10, 0, 0, 1]")),
            (Msgs{"mini.yaml:18:5: agents[0]: must be a mapping"}));
}

TEST(ScenarioLoaderRules, AgentFieldMustBeFinite) {
  EXPECT_EQ(ErrorsOf(With(kMini, "theta: -pi, v: 1}", "theta: -pi, v: .nan}")),
            (Msgs{"mini.yaml:20:35: agents[2].v = .nan: must be finite"}));
  EXPECT_EQ(ErrorsOf(With(kMini, "{x: 10, y: 0,", "{x: .inf, y: 0,")),
            (Msgs{"mini.yaml:18:9: agents[0].x = .inf: must be finite"}));
}

TEST(ScenarioLoaderRules, UnknownFormationNameListsBuiltins) {
  EXPECT_EQ(ErrorsOf(With(kMini, "formation: polygon", "formation: hexagn")),
            (Msgs{"mini.yaml:21:12: formation = hexagn: unknown formation (built-in: hexagon, "
                  "line, triangle, polygon, grid, wedge; or a mapping with slots); did you mean "
                  "'hexagon'?"}));
}

TEST(ScenarioLoaderRules, UnknownFormationShape) {
  EXPECT_EQ(ErrorsOf(With(kMini, "formation: polygon", "formation: {shape: star}")),
            (Msgs{"mini.yaml:21:20: formation.shape = star: unknown shape (built-in: hexagon, "
                  "line, triangle, polygon, grid, wedge)"}));
  EXPECT_EQ(ErrorsOf(With(kMini, "formation: polygon", "formation: {shape: two_ring}")),
            (Msgs{"mini.yaml:21:20: formation.shape = two_ring: a 3D shape: only for model 3d "
                  "(this run is 2d)"}));
}

const std::string kCustomFormation =
    "formation:\n"
    "  name: tri\n"
    "  slots:\n"
    "    - {d: 5, alpha: 0}\n"
    "    - {d: 5, alpha: 2pi/3}\n"
    "    - {d: 6, alpha: -2pi/3}\n";

std::string MiniWithSlots(const std::string& from, const std::string& to) {
  return With(With(kMini, "formation: polygon\n", kCustomFormation), from, to);
}

TEST(ScenarioLoaderRules, SlotDMustBePositive) {
  // Slot values are checked where they are parsed; the message names the slot's key
  // path, its line and the value as written.
  const Msgs errors = ErrorsOf(MiniWithSlots("{d: 6,", "{d: -6,"));
  ASSERT_EQ(errors.size(), 1u);
  EXPECT_EQ(WithoutLocation(errors[0]), "formation.slots[2].d = -6: must be > 0");
  EXPECT_EQ(errors[0].rfind("mini.yaml:", 0), 0u);
  const Msgs zero = ErrorsOf(MiniWithSlots("{d: 6,", "{d: 0,"));
  ASSERT_EQ(zero.size(), 1u);
  EXPECT_EQ(WithoutLocation(zero[0]), "formation.slots[2].d = 0: must be > 0");
}

TEST(ScenarioLoaderRules, SlotDMessageLocatesTheSlot) {
  EXPECT_EQ(ErrorsOf(MiniWithSlots("{d: 6,", "{d: -0.1,")),
            (Msgs{"mini.yaml:26:11: formation.slots[2].d = -0.1: must be > 0"}));
}

TEST(ScenarioLoaderRules, SlotNaNGivesOneMessage) {
  EXPECT_EQ(ErrorsOf(MiniWithSlots("{d: 6,", "{d: .nan,")),
            (Msgs{"mini.yaml:26:11: formation.slots[2].d = .nan: must be finite"}));
}

TEST(ScenarioLoaderRules, SlotFieldsAreRequired) {
  const Msgs errors = ErrorsOf(MiniWithSlots("{d: 6, alpha: -2pi/3}", "{d: 6}"));
  ASSERT_FALSE(errors.empty());
  EXPECT_EQ(errors[0], "mini.yaml:26:7: formation.slots[2].alpha: is required (an angle)");
}

TEST(ScenarioLoaderRules, CoincidentSlotsAreRejected) {
  const Msgs same = ErrorsOf(MiniWithSlots("{d: 5, alpha: 2pi/3}", "{d: 5, alpha: 0}"));
  EXPECT_EQ(same, (Msgs{"mini.yaml:22:3: formation.slots[0] and slots[1]: are at the same "
                        "point (0 m apart); slots must be distinct"}));
  // The same point written with alpha 2 pi apart.
  const Msgs wrapped = ErrorsOf(MiniWithSlots("{d: 5, alpha: 2pi/3}", "{d: 5, alpha: 2pi}"));
  ASSERT_EQ(wrapped.size(), 1u);
  EXPECT_EQ(wrapped[0].rfind("mini.yaml:22:3: formation.slots[0] and slots[1]: are at the "
                             "same point (",
                             0),
            0u)
      << wrapped[0];
}

TEST(ScenarioLoaderRules, SlotCountMustEqualAgentCount) {
  EXPECT_EQ(ErrorsOf(MiniWithSlots("    - {d: 6, alpha: -2pi/3}\n", "")),
            (Msgs{"mini.yaml:22:3: formation.slots: has 2 slots for 3 agents; the slot count "
                  "must equal the agent count"}));
}

// ---------------------------------------------------------------- shapes for any count

// kMini with `count` generated agents and the given formation.
std::string GeneratedWith(int count, const std::string& formation) {
  return With(
      With(kMini, kAgents,
           "agents: {generate: {count: " + std::to_string(count) + ", radius: 50, speed: 1}}\n"),
      "formation: polygon\n", "formation: " + formation + "\n");
}

TEST(ScenarioLoaderShapes, NamesAndSpacedShapesForAnyAgentCount) {
  for (int n : {1, 2, 3, 7, 30, 500}) {
    for (const std::string& shape : SpacedFormationNames()) {
      SCOPED_TRACE(shape + " for " + std::to_string(n));
      const Scenario plain = ParseScenario(GeneratedWith(n, shape), "gen.yaml");
      EXPECT_EQ(plain.formation.name, shape);
      EXPECT_EQ(plain.formation.slots.size(), static_cast<std::size_t>(n));
      const Scenario spaced =
          ParseScenario(GeneratedWith(n, "{shape: " + shape + ", spacing: 2}"), "gen.yaml");
      const auto expected = BuiltinFormation(shape, n, AgentModel::k2D, nullptr, 2.0);
      ASSERT_TRUE(expected.has_value());
      ASSERT_EQ(spaced.formation.slots.size(), expected->slots.size());
      for (std::size_t i = 0; i < expected->slots.size(); ++i) {
        EXPECT_EQ(spaced.formation.slots[i].d, expected->slots[i].d) << i;
        EXPECT_EQ(spaced.formation.slots[i].alpha, expected->slots[i].alpha) << i;
      }
    }
  }
  // -n overrides the generated count, and the shape follows.
  EXPECT_EQ(ParseScenario(GeneratedWith(6, "line"), "gen.yaml", 30).formation.slots.size(), 30u);
  // A polygon by spacing may still turn by a phase.
  const Scenario turned =
      ParseScenario(GeneratedWith(4, "{shape: polygon, spacing: 2, phase: pi/4}"), "gen.yaml");
  EXPECT_DOUBLE_EQ(turned.formation.slots[0].alpha, kPi / 4);
  EXPECT_DOUBLE_EQ(turned.formation.slots[0].d, PolygonRadiusForSpacing(4, 2.0));
}

TEST(ScenarioLoaderShapes, BadSpacingIsRefusedNamingTheKey) {
  EXPECT_EQ(ErrorsOf(GeneratedWith(30, "{shape: line, spacing: 1e-9}")),
            (Msgs{"mini.yaml:18:35: formation.spacing = " + NumberText(1e-9) +
                  ": must be finite and >= 1e-6 m (slots closer than that are one point)"}));
  EXPECT_EQ(ErrorsOf(GeneratedWith(30, "{shape: line, spacing: -2}")),
            (Msgs{"mini.yaml:18:35: formation.spacing = -2: must be > 0"}));
  EXPECT_EQ(ErrorsOf(GeneratedWith(30, "{shape: polygon, spacing: 2, radius: 3}")),
            (Msgs{"mini.yaml:18:38: formation.spacing: give radius or spacing, not both"}));
  EXPECT_EQ(ErrorsOf(GeneratedWith(30, "{shape: line, spacnig: 2}")),
            (Msgs{"mini.yaml:18:26: formation.spacnig: unknown key; did you mean 'spacing'?"}));
  EXPECT_EQ(ErrorsOf(GeneratedWith(30, "{shape: pentagon}")),
            (Msgs{"mini.yaml:18:20: formation.shape = pentagon: unknown shape (built-in: "
                  "hexagon, line, triangle, polygon, grid, wedge); did you mean 'hexagon'?"}));
}

TEST(ScenarioLoaderShapes, ADirectoryIsNamedAsOne) {
  TempDir dir;
  ASSERT_FALSE(dir.path().empty());
  try {
    LoadScenarioFile(dir.path());
    FAIL() << "no ConfigError";
  } catch (const ConfigError& e) {
    EXPECT_EQ(e.messages(), (Msgs{dir.path() + ": is a directory (a scenario or formation is a "
                                               "YAML file)"}));
  }
}

TEST(ScenarioLoaderRules, SlotListMustNotBeEmpty) {
  EXPECT_EQ(ErrorsOf(With(kMini, "formation: polygon", "formation: {name: none, slots: []}")),
            (Msgs{"mini.yaml:21:12: formation.slots: must hold at least one slot",
                  "mini.yaml:21:12: formation.slots: has 0 slots for 3 agents; the slot count "
                  "must equal the agent count"}));
  EXPECT_EQ(ErrorsOf(With(kMini, "formation: polygon", "formation: {name: none, slots: 3}")),
            (Msgs{"mini.yaml:21:32: formation.slots: must be a list of {d, alpha}"}));
}

const std::string kReshapes =
    "reshapes:\n"
    "  - {t: 2, formation: polygon}\n"
    "  - {t: 5, formation: {shape: polygon, radius: 5}}\n";

TEST(ScenarioLoaderRules, ReshapeTimesMustIncrease) {
  const std::string rule = ": must increase and lie in (0, duration)";
  EXPECT_EQ(ErrorsOf(kMini + With(kReshapes, "{t: 5,", "{t: 2,")),
            (Msgs{"mini.yaml:24:9: reshapes[1].t = 2" + rule}));
  EXPECT_EQ(ErrorsOf(kMini + With(kReshapes, "{t: 5,", "{t: 1.5,")),
            (Msgs{"mini.yaml:24:9: reshapes[1].t = 1.5" + rule}));
}

TEST(ScenarioLoaderRules, ReshapeTimesMustLieInsideTheRun) {
  const std::string rule = ": must increase and lie in (0, duration)";
  EXPECT_EQ(ErrorsOf(kMini + With(kReshapes, "{t: 5,", "{t: 10,")),
            (Msgs{"mini.yaml:24:9: reshapes[1].t = 10" + rule}));
  EXPECT_EQ(ErrorsOf(kMini + With(kReshapes, "{t: 5,", "{t: 12,")),
            (Msgs{"mini.yaml:24:9: reshapes[1].t = 12" + rule}));
}

TEST(ScenarioLoaderRules, ReshapeAtTimeZeroGivesOneMessage) {
  const Msgs errors = ErrorsOf(kMini + With(kReshapes, "{t: 2,", "{t: 0,"));
  ASSERT_EQ(errors.size(), 1u) << testing::PrintToString(errors);
  EXPECT_EQ(errors[0].rfind("mini.yaml:23:9: reshapes[0].t = 0: must ", 0), 0u) << errors[0];
}

TEST(ScenarioLoaderRules, ReshapeFormationIsValidated) {
  EXPECT_EQ(ErrorsOf(kMini + With(kReshapes, "{t: 2, formation: polygon}",
                                  "{t: 2, formation: {name: one, slots: [{d: 1, alpha: 0}]}}")),
            (Msgs{"mini.yaml:23:23: reshapes[0].formation.slots: has 1 slots for 3 agents; the "
                  "slot count must equal the agent count"}));
  EXPECT_EQ(ErrorsOf(kMini + With(kReshapes, "{t: 2, formation: polygon}", "{t: 2}")),
            (Msgs{"mini.yaml:23:5: reshapes[0].formation: is required (a formation name or "
                  "{name, slots})"}));
  EXPECT_EQ(ErrorsOf(kMini + "reshapes: {t: 2}\n"),
            (Msgs{"mini.yaml:22:11: reshapes: must be a list of {t, formation}"}));
}

TEST(ScenarioLoaderRules, DocumentMustBeAMapping) {
  EXPECT_EQ(ErrorsOf("- 1\n- 2\n"), (Msgs{"mini.yaml:1:1: document: must be a mapping"}));
}

TEST(ScenarioLoaderRules, YamlSyntaxErrorReportsLineAndColumn) {
  // yaml-cpp's own wording follows "YAML syntax error: "; the location is what we check.
  auto expect_syntax_error = [](const Msgs& errors, const std::string& location) {
    ASSERT_EQ(errors.size(), 1u) << testing::PrintToString(errors);
    const std::string prefix = location + ": YAML syntax error: ";
    EXPECT_EQ(errors[0].rfind(prefix, 0), 0u) << errors[0];
    EXPECT_GT(errors[0].size(), prefix.size()) << errors[0];
  };
  // A stray closing bracket: line 11, column 19.
  expect_syntax_error(ErrorsOf(With(kMini, "position: [0, 0]", "position: [0, 0]]")),
                      "mini.yaml:11:19");
  // A key indented under a scalar value: the ':' at line 4, column 6.
  expect_syntax_error(ErrorsOf(With(kMini, "duration: 10\n", "duration: 10\n  bad: 1\n")),
                      "mini.yaml:4:6");
  // An unterminated flow sequence on line 11 is noticed at the next key (line 12).
  expect_syntax_error(ErrorsOf(With(kMini, "position: [0, 0]", "position: [0, 0")),
                      "mini.yaml:12:15");
}

TEST(ScenarioLoaderRules, SeveralErrorsAreReportedTogether) {
  std::string text = With(kMini, "dt: 0.01", "dt: 0");
  text = With(text, "tolerance: 0.001", "tolerance: -1");
  text = With(text, "theta: -pi, v: 1}", "theta: -pi, v: .nan}");
  text = With(text, "formation: polygon", "formation: hexagn");
  text = With(text, "  frame_angle: 0", "  frame_angel: 0");
  try {
    ParseScenario(text, "many.yaml");
    FAIL() << "no ConfigError";
  } catch (const ConfigError& e) {
    const Msgs expected = {
        "many.yaml:2:5: dt = 0: must be > 0",
        "many.yaml:5:12: tolerance = -1: must be > 0",
        "many.yaml:14:3: leader.frame_angel: unknown key; did you mean 'frame_angle'?",
        "many.yaml:20:35: agents[2].v = .nan: must be finite",
        "many.yaml:21:12: formation = hexagn: unknown formation (built-in: hexagon, line, "
        "triangle, polygon, grid, wedge; or a mapping with slots); did you mean 'hexagon'?",
    };
    EXPECT_EQ(e.messages(), expected);
    std::string joined;
    for (const auto& m : expected) joined += (joined.empty() ? "" : "\n") + m;
    EXPECT_EQ(std::string(e.what()), joined);
  }
}

TEST(ScenarioLoaderRules, InvalidSubMappingGivesOneMessage) {
  EXPECT_EQ(ErrorsOf(With(kMini, "  vl2_distance: 10\n", "  vl2_distance: 10\n  path_rate: [1]\n")),
            (Msgs{"mini.yaml:16:14: leader.path_rate: must be a mapping"}));
  EXPECT_EQ(ErrorsOf(With(kMini,
                          "  gains:\n    distance: {lambda: 0.5, gamma: 0.4}\n"
                          "    angle: {lambda: 0.7, gamma: 0.6}\n",
                          "  gains: 5\n")),
            (Msgs{"mini.yaml:7:10: controller.gains: must be a mapping"}));
}

TEST(ScenarioLoaderRules, Vl2SpeedInvalidGivesOneMessage) {
  EXPECT_EQ(ErrorsOf(With(kMini, "vl2_speed: 2}", "vl2_speed: .nan}")),
            (Msgs{"mini.yaml:16:39: leader.frame.vl2_speed = .nan: must be finite"}));
  EXPECT_EQ(ErrorsOf(With(kMini, "{mode: vl2_speed, vl2_speed: 2}", "{mode: vl2_speed}")),
            (Msgs{"mini.yaml:16:10: leader.frame.vl2_speed: is required (a number)"}));
}

TEST(ScenarioLoaderRules, InvalidDurationDoesNotCascadeIntoReshapes) {
  EXPECT_EQ(ErrorsOf(With(kMini, "duration: 10", "duration: .nan") + kReshapes),
            (Msgs{"mini.yaml:3:11: duration = .nan: must be finite"}));
}

// ---------------------------------------------------------------- formation files

TEST(FormationLoader, ParseFormationCustomSlots) {
  const Formation f = ParseFormation(
      "name: wedge\nslots:\n  - {d: 3, alpha: pi/4}\n  - {d: 3, alpha: -pi/4}\n"
      "  - {d: 6, alpha: pi}\n",
      "f.yaml", 3);
  EXPECT_EQ(f.name, "wedge");
  ASSERT_EQ(f.slots.size(), 3u);
  EXPECT_DOUBLE_EQ(f.slots[0].d, 3.0);
  EXPECT_DOUBLE_EQ(f.slots[0].alpha, kPi / 4);
  EXPECT_DOUBLE_EQ(f.slots[1].alpha, -kPi / 4);
  EXPECT_DOUBLE_EQ(f.slots[2].d, 6.0);
  EXPECT_DOUBLE_EQ(f.slots[2].alpha, kPi);
}

TEST(FormationLoader, ParseFormationBuiltinNameAndPolygonShape) {
  const Formation hex = ParseFormation("hexagon", "f.yaml", 6);
  EXPECT_EQ(hex.name, "hexagon");
  EXPECT_EQ(hex.slots.size(), 6u);
  const Formation poly = ParseFormation("{shape: polygon, radius: 4, phase: pi/4}", "f.yaml", 4);
  EXPECT_EQ(poly.name, "polygon");
  ASSERT_EQ(poly.slots.size(), 4u);
  EXPECT_DOUBLE_EQ(poly.slots[0].d, 4.0);
  EXPECT_DOUBLE_EQ(poly.slots[0].alpha, kPi / 4);
  EXPECT_DOUBLE_EQ(poly.slots[1].alpha, 3 * kPi / 4);
}

TEST(FormationLoader, ParseFormationErrors) {
  EXPECT_EQ(FormationErrorsOf("slots: [{d: 1, alpha: 0}]\n", 1),
            (Msgs{"f.yaml:1:1: formation.name: is required (a string)"}));
  EXPECT_EQ(FormationErrorsOf("name: x\nslots: [{d: 1, alpha: 0}]\n", 2),
            (Msgs{"f.yaml:1:1: formation.slots: has 1 slots for 2 agents; the slot count must "
                  "equal the agent count"}));
  EXPECT_EQ(FormationErrorsOf("name: x\nslots: [{d: 1, alpha: 0, beta: 1}]\n", 1),
            (Msgs{"f.yaml:2:26: formation.slots[0].beta: unknown key"}));
  EXPECT_EQ(FormationErrorsOf("[1, 2]\n", 1), (Msgs{"f.yaml:1:1: formation: must be a mapping"}));
  EXPECT_EQ(FormationErrorsOf("square", 4),
            (Msgs{"f.yaml:1:1: formation = square: unknown formation (built-in: hexagon, line, "
                  "triangle, polygon, grid, wedge; or a mapping with slots)"}));
}

TEST(FormationLoader, LoadFormationFileReadsCustomSlots) {
  TempDir dir;
  ASSERT_FALSE(dir.path().empty());
  const std::string path = dir.Write(
      "wedge.yaml", "name: wedge\nslots:\n  - {d: 3, alpha: 5pi/6}\n  - {d: 4, alpha: -0.5}\n");
  const Formation f = LoadFormationFile(path, 2);
  EXPECT_EQ(f.name, "wedge");
  ASSERT_EQ(f.slots.size(), 2u);
  EXPECT_DOUBLE_EQ(f.slots[0].alpha, 5 * kPi / 6);
  EXPECT_DOUBLE_EQ(f.slots[1].d, 4.0);
  // Errors name the file.
  const std::string bad = dir.Write("bad.yaml", "name: bad\nslots:\n  - {d: 3, alpha: 0}\n");
  try {
    LoadFormationFile(bad, 2);
    FAIL() << "no ConfigError";
  } catch (const ConfigError& e) {
    EXPECT_EQ(e.messages(),
              (Msgs{bad + ":1:1: formation.slots: has 1 slots for 2 agents; the slot count must "
                          "equal the agent count"}));
  }
}

TEST(FormationLoader, LoadFormationFileMissingPathIsNamed) {
  const std::string path = "/nonexistent/formations/none.yaml";
  try {
    LoadFormationFile(path, 6);
    FAIL() << "no ConfigError";
  } catch (const ConfigError& e) {
    EXPECT_EQ(e.messages(), (Msgs{path + ": cannot open file"}));
    EXPECT_NE(std::string(e.what()).find(path), std::string::npos);
  }
}

}  // namespace
}  // namespace swarm

namespace swarm {
namespace {

// Rules added after review: duplicate keys, hex floats, dt vs duration, reshape ticks,
// keys of another frame mode.
TEST(ScenarioLoaderRules, DuplicateKeyIsRejected) {
  EXPECT_EQ(ErrorsOf(With(kMini, "dt: 0.01\n", "dt: 0.01\ndt: -5\n")),
            (Msgs{"mini.yaml:3:1: dt: duplicate key"}));
}

TEST(ScenarioLoaderRules, HexFloatIsNotANumber) {
  EXPECT_EQ(ErrorsOf(With(kMini, "dt: 0.01\n", "dt: 0x10\n")),
            (Msgs{"mini.yaml:2:5: dt = 0x10: must be a number"}));
}

TEST(ScenarioLoaderRules, DtMustNotExceedDuration) {
  EXPECT_EQ(ErrorsOf(With(kMini, "dt: 0.01\n", "dt: 20\n")),
            (Msgs{"mini.yaml:2:5: dt = 20: must be <= duration (10)"}));
}

TEST(ScenarioLoaderRules, ReshapeTimeMustBeOnATick) {
  EXPECT_EQ(ErrorsOf(kMini + "reshapes:\n  - {t: 0.505, formation: polygon}\n"),
            (Msgs{"mini.yaml:23:9: reshapes[0].t = 0.505: must be a multiple of dt (0.01); "
                  "formations change on a tick"}));
}

TEST(ScenarioLoaderRules, KeyOfAnotherFrameModeIsRejected) {
  EXPECT_EQ(ErrorsOf(With(kMini, "frame: {mode: vl2_speed, vl2_speed: 2}",
                          "frame: {mode: follow_path, vl2_speed: 2}")),
            (Msgs{"mini.yaml:16:41: leader.frame.vl2_speed: only used with mode vl2_speed "
                  "(mode is follow_path)"}));
}

}  // namespace
}  // namespace swarm

namespace swarm {
namespace {

const std::string kGenerated = With(kMini, kAgents,
                                    "agents:\n  generate: {count: 5, center: [1, 2], radius: 3, "
                                    "speed: 2, seed: 9}\n");

TEST(ScenarioLoaderAgents, GeneratedAgentsAreSeededAndInTheDisc) {
  const Scenario a = ParseScenario(kGenerated, "gen.yaml");
  const Scenario b = ParseScenario(kGenerated, "gen.yaml");
  ASSERT_EQ(a.agents.size(), 5u);
  ASSERT_EQ(a.formation.slots.size(), 5u);  // the polygon follows the count
  for (std::size_t i = 0; i < a.agents.size(); ++i) {
    EXPECT_EQ(a.agents[i].x, b.agents[i].x);
    EXPECT_LE(std::hypot(a.agents[i].x - 1, a.agents[i].y - 2), 3.0);
    EXPECT_EQ(a.agents[i].v, 2.0);
  }
}

TEST(ScenarioLoaderAgents, CountOverrideResizesGeneratedAgents) {
  const Scenario sc = ParseScenario(kGenerated, "gen.yaml", 30);
  EXPECT_EQ(sc.agents.size(), 30u);
  EXPECT_EQ(sc.formation.slots.size(), 30u);
}

TEST(ScenarioLoaderAgents, CountOverrideMustMatchAnExplicitList) {
  try {
    ParseScenario(kMini, "mini.yaml", 7);
    FAIL() << "expected ConfigError";
  } catch (const ConfigError& e) {
    ASSERT_EQ(e.messages().size(), 1u);
    EXPECT_NE(e.messages()[0].find("agents: lists"), std::string::npos) << e.messages()[0];
    EXPECT_NE(e.messages()[0].find("7 were asked for (-n)"), std::string::npos);
  }
  EXPECT_THROW(ParseScenario(kMini, "mini.yaml", 0), ConfigError);
}

}  // namespace
}  // namespace swarm

namespace swarm {
namespace {

TEST(ScenarioLoaderRules, InfeasibleGuidanceIsRefused) {
  // The 10 m polygon turning with VL2 (vl2_speed mode: |Omega| <= (1 + 2)/10) needs up to
  // 1 + 10 * 0.3 = 4 m/s.
  const Msgs errors =
      ErrorsOf(With(kMini, "controller:\n", "controller:\n  limits: {v_max: 1.5}\n"));
  ASSERT_EQ(errors.size(), 1u);
  EXPECT_NE(errors[0].find("controller.limits.v_max = 1.5: infeasible guidance: the slots need up "
                           "to 4.000000 m/s"),
            std::string::npos)
      << errors[0];
}

TEST(ScenarioLoaderRules, SpeedLimitsMustBeOrdered) {
  const Msgs errors =
      ErrorsOf(With(kMini, "controller:\n", "controller:\n  limits: {v_min: 3, v_max: 2}\n"));
  ASSERT_EQ(errors.size(), 1u);
  EXPECT_NE(errors[0].find("controller.limits.v_max = 2: must exceed v_min"), std::string::npos)
      << errors[0];
}

TEST(ScenarioLoaderRules, RobustAndDisturbanceKeysAreChecked) {
  auto only = [](const Msgs& m, const std::string& needle) {
    ASSERT_EQ(m.size(), 1u);
    EXPECT_NE(m[0].find(needle), std::string::npos) << m[0];
  };
  only(ErrorsOf(
           With(kMini, "controller:\n", "controller:\n  robust: {rho: 0.3, epsilon: 1, k: 1}\n")),
       "controller.robust.k = 1: must be < 1");
  only(ErrorsOf(With(kMini, "controller:\n", "controller:\n  robust: {rho: 0.3}\n")),
       "controller.robust.epsilon: is required");
  only(ErrorsOf(With(kMini, "controller:\n", "controller:\n  robust: {rho: -1, epsilon: 1}\n")),
       "controller.robust.rho = -1: must be >= 0");
  only(ErrorsOf(kMini + "disturbance: {omega: {random: -0.1}}\n"),
       "disturbance.omega.random = -0.1: must be >= 0");
  only(ErrorsOf(kMini + "disturbance: {omega: {random: 0.1, random_period: 0}}\n"),
       "disturbance.omega.random_period = 0: must be > 0");
  only(ErrorsOf(kMini + "disturbance: {seed: -3}\n"),
       "disturbance.seed = -3: must be an integer >= 0");
  only(ErrorsOf(kMini + "disturbance: {omega: {bias: .nan}}\n"),
       "disturbance.omega.bias = .nan: must be finite");
  only(ErrorsOf(kMini + "disturbance: {w: {bias: 1}}\n"), "disturbance.w");

  const Scenario sc = ParseScenario(
      With(kMini, "controller:\n",
           "controller:\n  robust: {enabled: false, rho: 0.3, epsilon: 2, weights: {angle: 9}}\n") +
          "disturbance: {seed: 5, u: {bias: 0.1, amplitude: 0.2, frequency: 1, random: 0.3}}\n",
      "mini.yaml");
  EXPECT_FALSE(sc.controller.robust.enabled);
  EXPECT_DOUBLE_EQ(sc.controller.robust.epsilon, 2.0);
  EXPECT_DOUBLE_EQ(sc.controller.robust.weight_angle, 9.0);
  EXPECT_EQ(sc.disturbance.seed, 5u);
  EXPECT_DOUBLE_EQ(sc.disturbance.u.Bound(), 0.6);
  EXPECT_TRUE(sc.disturbance.omega.Zero());
}

}  // namespace
}  // namespace swarm

namespace swarm {
namespace {

// ---- 3D runs (model: 3d) ---------------------------------------------------------------

// A valid 3D scenario. Line numbers matter:
//  1 name  2 model  3 dt  4 duration  5 controller  6 gains_3d  7 limits  8 leader
//  9 position  10 altitude  11 path_heading  12 speed  13 vl2_distance  14 climb_rate
//  15 frame  16 agents  17-22 agent 0..5  23 formation
const std::string k3D =
    "name: mini3d\n"
    "model: 3d\n"
    "dt: 0.01\n"
    "duration: 10\n"
    "controller:\n"
    "  gains_3d: {j: [0.8, 0.8, 0.9], k: [0.6, 0.6, 0.7]}\n"
    "  limits: {tau_max: 2}\n"
    "leader:\n"
    "  position: [0, 0]\n"
    "  altitude: 3\n"
    "  path_heading: 0\n"
    "  speed: 2\n"
    "  vl2_distance: 10\n"
    "  climb_rate: {offset: 0.5, amplitude: 0.1, frequency: 0.2}\n"
    "  frame: {mode: rate, rate: 0.1}\n"
    "agents:\n"
    "  - {x: 10, y: 0, z: 0, theta: 0, phi: 0.1, v: 2}\n"
    "  - {x: 0, y: 10, z: 1, theta: pi/2, v: 2}\n"
    "  - {x: -10, y: 0, z: 2, theta: 0, v: 2}\n"
    "  - {x: 0, y: -10, z: 3, theta: 0, v: 2}\n"
    "  - {x: 0, y: 0, z: 12, theta: 0, v: 2}\n"
    "  - {x: 0, y: 0, z: -8, theta: 0, v: 2}\n"
    "formation: octahedron\n";

TEST(ScenarioLoader3D, ValidScenarioLoadsEveryKey) {
  const Scenario sc = ParseScenario(k3D, "mini3d.yaml");
  EXPECT_EQ(sc.model, AgentModel::k3D);
  EXPECT_TRUE(sc.agents.empty());
  ASSERT_EQ(sc.agents_3d.size(), 6u);
  EXPECT_EQ(sc.AgentCount(), 6u);
  EXPECT_DOUBLE_EQ(sc.agents_3d[1].z, 1.0);
  EXPECT_DOUBLE_EQ(sc.agents_3d[0].phi, 0.1);
  EXPECT_DOUBLE_EQ(sc.agents_3d[1].phi, 0.0);  // phi defaults to 0
  EXPECT_DOUBLE_EQ(sc.controller_3d.gains.j.z(), 0.9);
  EXPECT_DOUBLE_EQ(sc.controller_3d.gains.k.x(), 0.6);
  EXPECT_DOUBLE_EQ(sc.controller_3d.limits.tau_max, 2.0);
  EXPECT_DOUBLE_EQ(sc.leader_initial.altitude, 3.0);
  EXPECT_DOUBLE_EQ(sc.leader.climb_rate.offset, 0.5);
  EXPECT_DOUBLE_EQ(sc.leader.climb_rate.amplitude, 0.1);
  ASSERT_EQ(sc.formation.slots.size(), 6u);
  EXPECT_DOUBLE_EQ(sc.formation.slots[4].z, 10.0);
  EXPECT_DOUBLE_EQ(sc.formation.slots[4].d, 0.0);
}

TEST(ScenarioLoader3D, ModeDefaultsTo2dAndMustBeKnown) {
  EXPECT_EQ(ParseScenario(kMini, "mini.yaml").model, AgentModel::k2D);
  EXPECT_EQ(ErrorsOf(With(k3D, "model: 3d", "model: 4d"), "mini3d.yaml"),
            (Msgs{"mini3d.yaml:2:8: model = 4d: must be 2d or 3d"}));
}

TEST(ScenarioLoader3D, GainsMustBeThreePositiveNumbers) {
  EXPECT_EQ(ErrorsOf(With(k3D, "j: [0.8, 0.8, 0.9]", "j: [0.8, -1, 0.9]"), "mini3d.yaml"),
            (Msgs{"mini3d.yaml:6:23: controller.gains_3d.j[1] = -1: must be > 0"}));
  EXPECT_EQ(ErrorsOf(With(k3D, "j: [0.8, 0.8, 0.9]", "j: [0.8, 0.8]"), "mini3d.yaml"),
            (Msgs{"mini3d.yaml:6:17: controller.gains_3d.j = [...]: must be [x, y, z] (one gain "
                  "per axis)"}));
  EXPECT_EQ(ErrorsOf(With(k3D, "k: [0.6, 0.6, 0.7]", "k: [0.6, .nan, 0.7]"), "mini3d.yaml"),
            (Msgs{"mini3d.yaml:6:43: controller.gains_3d.k[1] = .nan: must be finite"}));
}

TEST(ScenarioLoader3D, TauMaxMustBePositiveAndIs3dOnly) {
  EXPECT_EQ(ErrorsOf(With(k3D, "tau_max: 2", "tau_max: 0"), "mini3d.yaml"),
            (Msgs{"mini3d.yaml:7:21: controller.limits.tau_max = 0: must be > 0"}));
  EXPECT_EQ(ErrorsOf(With(kMini, "controller:\n", "controller:\n  limits: {tau_max: 1}\n")),
            (Msgs{"mini.yaml:7:21: controller.limits.tau_max: only for model 3d (a 2D agent has "
                  "no climb rate)"}));
}

TEST(ScenarioLoader3D, TwoDOnlyKeysAreRefusedIn3d) {
  EXPECT_EQ(ErrorsOf(With(k3D, "controller:\n",
                          "controller:\n  gains: {distance: {lambda: 1, gamma: 2}}\n"),
                     "mini3d.yaml"),
            (Msgs{"mini3d.yaml:6:10: controller.gains: only for model 2d (3D runs use gains_3d)"}));
  EXPECT_EQ(ErrorsOf(With(k3D, "controller:\n", "controller:\n  standstill: {enabled: true}\n"),
                     "mini3d.yaml"),
            (Msgs{"mini3d.yaml:6:15: controller.standstill: only for model 2d (3D runs use "
                  "gains_3d)"}));
  EXPECT_EQ(ErrorsOf(With(k3D, "controller:\n",
                          "controller:\n  robust: {rho: 0.3, epsilon: 1, weights: {angle: 9}}\n"),
                     "mini3d.yaml"),
            (Msgs{"mini3d.yaml:6:43: controller.robust.weights: only for model 2d (the 3D axes "
                  "share one unit, m: Q = I, docs/math.md section 5.3)"}));
}

// The 3D plant's disturbance on [omega, tau, u] and the 3D robust term (math.md 5.3): the
// keys load into the 3D options, are checked as in 2D, and rho must bound all three
// channels.
TEST(ScenarioLoader3D, DisturbanceAndRobustTermLoad) {
  const Scenario sc = ParseScenario(
      With(k3D, "controller:\n", "controller:\n  robust: {rho: 0.5, epsilon: 0.2, k: 0.1}\n") +
          "disturbance:\n"
          "  seed: 4\n"
          "  omega: {bias: 0.03}\n"
          "  tau: {bias: -0.02, amplitude: 0.1, frequency: 0.5, phase: 1, random: 0.2, "
          "random_period: 0.3}\n"
          "  u: {random: 0.1}\n",
      "mini3d.yaml");
  const RobustOptions3D& r = sc.controller_3d.robust;
  EXPECT_TRUE(r.enabled);
  EXPECT_DOUBLE_EQ(r.rho, 0.5);
  EXPECT_DOUBLE_EQ(r.epsilon, 0.2);
  EXPECT_DOUBLE_EQ(r.k, 0.1);
  EXPECT_FALSE(sc.controller.robust.enabled);  // the 2D options stay untouched
  EXPECT_EQ(sc.disturbance.seed, 4u);
  EXPECT_DOUBLE_EQ(sc.disturbance.tau.bias, -0.02);
  EXPECT_DOUBLE_EQ(sc.disturbance.tau.phase, 1.0);
  EXPECT_DOUBLE_EQ(sc.disturbance.tau.random_period, 0.3);
  EXPECT_DOUBLE_EQ(sc.disturbance.tau.Bound(), 0.32);
  EXPECT_DOUBLE_EQ(sc.disturbance.omega.bias, 0.03);
  EXPECT_DOUBLE_EQ(sc.disturbance.u.random, 0.1);
  const Scenario off = ParseScenario(
      With(k3D, "controller:\n", "controller:\n  robust: {enabled: false, rho: 0, epsilon: 1}\n"),
      "mini3d.yaml");
  EXPECT_FALSE(off.controller_3d.robust.enabled);
}

TEST(ScenarioLoader3D, RobustAndDisturbanceValuesAreChecked) {
  auto robust = [](const std::string& keys) {
    return ErrorsOf(With(k3D, "controller:\n", "controller:\n  robust: " + keys + "\n"),
                    "mini3d.yaml");
  };
  EXPECT_EQ(robust("{rho: -1, epsilon: 1}"),
            (Msgs{"mini3d.yaml:6:17: controller.robust.rho = -1: must be >= 0"}));
  EXPECT_EQ(robust("{rho: 0.3, epsilon: 1, k: 1}"),
            (Msgs{"mini3d.yaml:6:37: controller.robust.k = 1: must be < 1 (|delta| <= rho + k "
                  "|du| needs k in [0, 1))"}));
  EXPECT_EQ(robust("{rho: 0.3}"),
            (Msgs{"mini3d.yaml:6:11: controller.robust.epsilon: is required (a number)"}));
  EXPECT_EQ(robust("{rho: 0.3, epsilon: 0}"),
            (Msgs{"mini3d.yaml:6:31: controller.robust.epsilon = 0: must be > 0"}));
  EXPECT_EQ(robust("{rho: 0.3, epsilon: 1, enabled: yes}"),
            (Msgs{"mini3d.yaml:6:43: controller.robust.enabled = yes: must be true or false"}));
  EXPECT_EQ(robust("{rho: 0.3, epsilon: 1, gain: 2}"),
            (Msgs{"mini3d.yaml:6:34: controller.robust.gain: unknown key"}));
  EXPECT_EQ(robust("0.3"), (Msgs{"mini3d.yaml:6:11: controller.robust: must be a mapping"}));
  EXPECT_EQ(ErrorsOf(k3D + "disturbance: {tau: {random: -0.1}}\n", "mini3d.yaml"),
            (Msgs{"mini3d.yaml:24:29: disturbance.tau.random = -0.1: must be >= 0"}));
  EXPECT_EQ(ErrorsOf(k3D + "disturbance: {tau: {bias: 0.1, random: 0.1, random_period: 0}}\n",
                     "mini3d.yaml"),
            (Msgs{"mini3d.yaml:24:60: disturbance.tau.random_period = 0: must be > 0"}));
  // rho must bound |[delta_omega, delta_tau, delta_u]|: 0.3 and 0.4 give 0.5.
  EXPECT_EQ(
      ErrorsOf(With(k3D, "controller:\n", "controller:\n  robust: {rho: 0.49, epsilon: 1}\n") +
                   "disturbance: {tau: {bias: 0.3}, u: {amplitude: 0.4}}\n",
               "mini3d.yaml"),
      (Msgs{"mini3d.yaml:6:17: controller.robust.rho = 0.49: must be >= the disturbance bound 0.5 "
            "(|[delta_omega, delta_tau, delta_u]| <= sqrt(omega bound^2 + tau bound^2 + u "
            "bound^2))"}));
  EXPECT_NO_THROW(
      ParseScenario(With(k3D, "controller:\n", "controller:\n  robust: {rho: 0.5, epsilon: 1}\n") +
                        "disturbance: {tau: {bias: 0.3}, u: {amplitude: 0.4}}\n",
                    "mini3d.yaml"));
}

TEST(ScenarioLoader3D, TauDisturbanceIsRefusedIn2d) {
  EXPECT_EQ(ErrorsOf(kMini + "disturbance: {omega: {bias: 0.1}, tau: {bias: 0.1}}\n"),
            (Msgs{"mini.yaml:22:40: disturbance.tau: only for model 3d (a 2D agent has no climb "
                  "rate)"}));
}

TEST(ScenarioLoader3D, ThreeDKeysAreRefusedIn2d) {
  EXPECT_EQ(ErrorsOf(With(kMini, "  speed: 1\n", "  speed: 1\n  climb_rate: 0.5\n")),
            (Msgs{"mini.yaml:14:15: leader.climb_rate: only for model 3d (this run is 2d)"}));
  EXPECT_EQ(ErrorsOf(With(kMini, "  speed: 1\n", "  speed: 1\n  altitude: 5\n")),
            (Msgs{"mini.yaml:14:13: leader.altitude: only for model 3d (this run is 2d)"}));
  EXPECT_EQ(ErrorsOf(With(kMini, "controller:\n", "controller:\n  gains_3d: {j: [1, 1, 1]}\n")),
            (Msgs{"mini.yaml:7:13: controller.gains_3d: only for model 3d (this run is 2d)"}));
  EXPECT_EQ(ErrorsOf(With(kMini, "formation: polygon", "formation: octahedron")),
            (Msgs{"mini.yaml:21:12: formation = octahedron: a 3D formation: only for model 3d"}));
  EXPECT_EQ(ErrorsOf(With(kMini, "formation: polygon",
                          "formation: {name: f, slots: [{d: 1, alpha: 0, z: 1}, {d: 2, alpha: 0}, "
                          "{d: 3, alpha: 0}]}")),
            (Msgs{"mini.yaml:21:50: formation.slots[0].z: only for model 3d (this run is 2d)"}));
}

TEST(ScenarioLoader3D, AgentValuesAreChecked) {
  EXPECT_EQ(ErrorsOf(With(k3D, "{x: 0, y: 10, z: 1,", "{x: 0, y: 10, z: .inf,"), "mini3d.yaml"),
            (Msgs{"mini3d.yaml:18:22: agents[1].z = .inf: must be finite"}));
  EXPECT_EQ(ErrorsOf(With(k3D, "phi: 0.1", "phi: pi/2"), "mini3d.yaml"),
            (Msgs{"mini3d.yaml:17:40: agents[0].phi = pi/2: must lie in (-pi/2, pi/2) (the climb "
                  "angle)"}));
  EXPECT_EQ(ErrorsOf(With(k3D, "{x: -10, y: 0, z: 2,", "{x: -10, y: 0,"), "mini3d.yaml"),
            (Msgs{"mini3d.yaml:19:5: agents[2].z: is required (a number)"}));
  EXPECT_EQ(ErrorsOf(With(k3D,
                          "agents:\n  - {x: 10, y: 0, z: 0, theta: 0, phi: 0.1, v: 2}\n"
                          "  - {x: 0, y: 10, z: 1, theta: pi/2, v: 2}\n"
                          "  - {x: -10, y: 0, z: 2, theta: 0, v: 2}\n"
                          "  - {x: 0, y: -10, z: 3, theta: 0, v: 2}\n"
                          "  - {x: 0, y: 0, z: 12, theta: 0, v: 2}\n"
                          "  - {x: 0, y: 0, z: -8, theta: 0, v: 2}\n",
                          "agents: {generate: {count: 6, radius: 5, speed: 1}}\n"),
                     "mini3d.yaml"),
            (Msgs{"mini3d.yaml:16:20: agents.generate: only for model 2d (list the 3D agents as "
                  "{x, y, z, theta, phi, v})"}));
}

TEST(ScenarioLoader3D, LeaderAltitudeAndClimbMustBeFinite) {
  EXPECT_EQ(ErrorsOf(With(k3D, "altitude: 3", "altitude: .nan"), "mini3d.yaml"),
            (Msgs{"mini3d.yaml:10:13: leader.altitude = .nan: must be finite"}));
  EXPECT_EQ(ErrorsOf(With(k3D, "offset: 0.5", "offset: x"), "mini3d.yaml"),
            (Msgs{"mini3d.yaml:14:24: leader.climb_rate.offset = x: must be a number"}));
}

TEST(ScenarioLoader3D, SlotsAsVectorsOrPolarWithAltitude) {
  const Scenario sc = ParseScenario(
      With(k3D, "formation: octahedron",
           "formation:\n  name: mixed\n  slots:\n    - {b: [10, 0, 0]}\n    - {b: [0, 10, 0]}\n"
           "    - {d: 10, alpha: pi, z: 0}\n    - {d: 10, alpha: -pi/2}\n    - {d: 0, z: 10}\n"
           "    - {b: [0, 0, -10]}\n"),
      "mini3d.yaml");
  ASSERT_EQ(sc.formation.slots.size(), 6u);
  EXPECT_DOUBLE_EQ(sc.formation.slots[1].d, 10.0);
  EXPECT_DOUBLE_EQ(sc.formation.slots[1].alpha, kPi / 2);
  EXPECT_DOUBLE_EQ(sc.formation.slots[4].z, 10.0);
  EXPECT_DOUBLE_EQ(sc.formation.slots[5].d, 0.0);
  EXPECT_DOUBLE_EQ(sc.formation.slots[5].z, -10.0);
}

TEST(ScenarioLoader3D, SlotRulesIn3d) {
  EXPECT_EQ(FormationErrorsOf3D("name: f\nslots:\n  - {b: [1, 2]}\n  - {d: 1, alpha: 0}\n", 2),
            (Msgs{"f.yaml:3:9: formation.slots[0].b = [...]: must be [x, y, z]"}));
  EXPECT_EQ(FormationErrorsOf3D("name: f\nslots:\n  - {b: [1, 0, 0], d: 1}\n  - {d: 2}\n", 2),
            (Msgs{"f.yaml:3:23: formation.slots[0].d: give either b or {d, alpha, z}, not both",
                  "f.yaml:4:5: formation.slots[1].alpha: is required (an angle)"}));
  EXPECT_EQ(FormationErrorsOf3D("name: f\nslots:\n  - {d: -1, alpha: 0}\n  - {d: 0, z: .nan}\n", 2),
            (Msgs{"f.yaml:3:9: formation.slots[0].d = -1: must be >= 0",
                  "f.yaml:4:15: formation.slots[1].z = .nan: must be finite"}));
  // b coinciding with another slot (d = 0 is fine, a coincident point is not).
  const Msgs coincident =
      FormationErrorsOf3D("name: f\nslots:\n  - {b: [0, 0, 5]}\n  - {d: 0, alpha: 1, z: 5}\n", 2);
  ASSERT_EQ(coincident.size(), 1u);
  EXPECT_NE(coincident[0].find("formation.slots[0] and slots[1]: are at the same point"),
            std::string::npos)
      << coincident[0];
}

TEST(ScenarioLoader3D, TwoRingNeedsAnEvenCount) {
  EXPECT_EQ(ErrorsOf(With(With(k3D, "formation: octahedron", "formation: two_ring"),
                          "  - {x: 0, y: 0, z: -8, theta: 0, v: 2}\n", ""),
                     "mini3d.yaml"),
            (Msgs{"mini3d.yaml:22:12: formation = two_ring: needs an even agent count >= 4 (the "
                  "run has 5)"}));
  const Scenario sc = ParseScenario(
      With(k3D, "formation: octahedron", "formation: {shape: two_ring, radius: 8, height: 2}"),
      "mini3d.yaml");
  EXPECT_EQ(sc.formation.name, "two_ring");
  EXPECT_DOUBLE_EQ(sc.formation.slots[0].z, -2.0);
  EXPECT_DOUBLE_EQ(sc.formation.slots[3].z, 2.0);
}

TEST(ScenarioLoader3D, ShippedClimbingScenariosLoad) {
  for (const char* name : {"climbing_two_ring.yaml", "climbing_octahedron_short.yaml",
                           "climbing_two_ring_disturbed.yaml", "climbing_two_ring_robust.yaml"}) {
    const Scenario sc = LoadScenarioFile(test_support::ConfigPath(name));
    EXPECT_EQ(sc.model, AgentModel::k3D) << name;
  }
}

}  // namespace
}  // namespace swarm

namespace swarm {
namespace {

// ---------------------------------------------------------------- membership (#12)

TEST(ScenarioLoaderMembers, OnAgentLossIsKeepOrRespace) {
  EXPECT_EQ(ParseScenario(kMini, "mini.yaml").on_agent_loss, AgentLossPolicy::kRespace);
  EXPECT_EQ(ParseScenario(kMini + "on_agent_loss: keep\n", "mini.yaml").on_agent_loss,
            AgentLossPolicy::kKeep);
  const Msgs errors = ErrorsOf(kMini + "on_agent_loss: drop\n");
  ASSERT_EQ(errors.size(), 1u);
  EXPECT_EQ(errors[0],
            "mini.yaml:22:16: on_agent_loss = drop: must be keep (survivors keep their slots) "
            "or respace (the formation re-planned for the survivors)");
}

TEST(ScenarioLoaderMembers, SurveillanceCountTakesSpares) {
  const std::string fig16 =
      test_support::ReadAll(test_support::ConfigPath("surveillance_fig16.yaml"));
  const Scenario planned = ParseScenario(fig16, "fig16.yaml");
  const Scenario spare =
      ParseScenario(With(fig16, "  count: plan", "  count: plan+1"), "fig16.yaml");
  EXPECT_EQ(spare.AgentCount(), planned.AgentCount() + 1);
  EXPECT_EQ(spare.surveillance.spares, 1);
  EXPECT_EQ(spare.surveillance.n_star, planned.surveillance.n_star);
  EXPECT_TRUE(spare.surveillance.count_from_plan);
  for (const char* bad : {"count: plan+", "count: plan+x", "count: plan+101", "count: plan-1"}) {
    const Msgs errors =
        ErrorsOf(With(fig16, "  count: plan", std::string("  ") + bad), "fig16.yaml");
    ASSERT_EQ(errors.size(), 1u) << bad;
    EXPECT_NE(errors[0].find("must be `plan` (the planner's N*), `plan+K` (N* and K spares"),
              std::string::npos)
        << errors[0];
  }
}

}  // namespace
}  // namespace swarm

namespace swarm {
namespace {

TEST(ScenarioLoaderFaults, FaultsAreReadAndChecked) {
  const Scenario sc = ParseScenario(kMini +
                                        "faults:\n"
                                        "  - {t: 2, kill: agent 3}\n"
                                        "  - {t: 4, restart: agent 3}\n"
                                        "  - {t: 6, stop: leader, for: 1.5}\n"
                                        "  - {t: 7, kill: coordinator}\n"
                                        "  - {t: 8, restart: coordinator}\n",
                                    "mini.yaml");
  ASSERT_EQ(sc.faults.size(), 5u);
  EXPECT_EQ(sc.faults[0].action, FaultSpec::Action::kKill);
  EXPECT_EQ(sc.faults[0].target, FaultSpec::Target::kAgent);
  EXPECT_EQ(sc.faults[0].agent, 3);
  EXPECT_EQ(sc.faults[1].action, FaultSpec::Action::kRestart);
  EXPECT_EQ(sc.faults[2].action, FaultSpec::Action::kStop);
  EXPECT_EQ(sc.faults[2].target, FaultSpec::Target::kLeader);
  EXPECT_EQ(sc.faults[2].agent, 0);
  EXPECT_DOUBLE_EQ(sc.faults[2].for_s, 1.5);
  EXPECT_EQ(sc.faults[3].target, FaultSpec::Target::kCoordinator);
  EXPECT_EQ(sc.faults[3].action, FaultSpec::Action::kKill);
  EXPECT_EQ(sc.faults[4].target, FaultSpec::Target::kCoordinator);
  EXPECT_EQ(sc.faults[4].action, FaultSpec::Action::kRestart);
  const Msgs errors = ErrorsOf(kMini +
                               "faults:\n"
                               "  - {t: 2, kill: agent 4}\n"
                               "  - {t: 1, kill: leader}\n"
                               "  - {t: 3, stop: leader}\n"
                               "  - {t: 3, kill: leader, for: 2}\n"
                               "  - {t: 3, kill: leader, stop: leader, for: 1}\n"
                               "  - {t: 3, stop: coordinator, for: 1}\n"
                               "  - {t: 3, kill: the coordinator}\n");
  ASSERT_EQ(errors.size(), 7u);
  EXPECT_EQ(
      WithoutLocation(errors[0]),
      "faults[0].kill = agent 4: must be `leader`, `coordinator` or `agent K` with K in 1..3");
  EXPECT_EQ(WithoutLocation(errors[1]),
            "faults[1].t = 1: must not decrease and lie in [0, duration)");
  EXPECT_NE(errors[2].find("faults[2].for"), std::string::npos) << errors[2];
  EXPECT_EQ(WithoutLocation(errors[3]),
            "faults[3].for: only a stop lasts (kill and restart are instants)");
  EXPECT_EQ(WithoutLocation(errors[4]),
            "faults[4]: must have exactly one of kill, restart, stop (it has 2)");
  EXPECT_EQ(WithoutLocation(errors[5]),
            "faults[5].stop = coordinator: the coordinator is killed and restarted, not "
            "stopped (its recording would lose the stop's samples with no mark of it)");
  EXPECT_NE(errors[6].find("faults[6].kill = the coordinator: must be"), std::string::npos)
      << errors[6];
}

// 3D agents run the law designed for the hold by default too (docs/math.md section 8.7);
// `continuous` keeps eq. 2.16 held.
TEST(ScenarioLoaderRules, LawIsReadFor3D) {
  EXPECT_EQ(ParseScenario(k3D, "mini3d.yaml").controller_3d.law, ControlLaw::kHold);
  EXPECT_EQ(ParseScenario(With(k3D, "controller:\n", "controller:\n  law: hold\n"), "mini3d.yaml")
                .controller_3d.law,
            ControlLaw::kHold);
  EXPECT_EQ(
      ParseScenario(With(k3D, "controller:\n", "controller:\n  law: continuous\n"), "mini3d.yaml")
          .controller_3d.law,
      ControlLaw::kContinuous);
  EXPECT_EQ(
      ErrorsOf(With(k3D, "controller:\n", "controller:\n  law: held\n"), "mini3d.yaml").size(), 1u);
}

}  // namespace
}  // namespace swarm
