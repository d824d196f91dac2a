#include "agent/control/formation_controller.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>

#include "agent/control/geometry.h"
#include "leader/structure/virtual_structure.h"

namespace swarm {
namespace {

// The chapter II leaders: VL1 a unicycle with omega = -0.2 sin(t/10), VL2 at speed 2.
VirtualStructure ChapterTwoLeaders() {
  return VirtualStructure(ChapterTwoLeaderParams(), ChapterTwoLeaderStart());
}

struct ChannelTrace {
  double e_l0 = 0, e_l_dot0 = 0, e_t0 = 0, e_t_dot0 = 0;
  double max_dev_l = 0, max_dev_t = 0, max_e_t = 0, min_e_t = 0;
  bool regular = true;
};

// How Trace applies the law.
enum class Feedback {
  kContinuous,      ///< eq. 2.9 evaluated at every RK4 stage: the continuous-time loop
  kHeldContinuous,  ///< eq. 2.9 evaluated at each tick and held over the step
  kHeldDesigned,    ///< the law designed for the hold (math.md section 8), held
};

// Runs one agent against the leaders and compares each channel to the analytic solution
// of e'' + (g + l) e' + g l e = 0. With Feedback::kContinuous the law is evaluated at
// every RK4 stage (leaders at the stage time), which integrates the continuous-time closed
// loop to O(dt^4) and so checks the law itself; otherwise the input is held over each
// step, as in the simulator: eq. 2.9 held deviates by O(dt) (checked separately), the law
// designed for the hold follows the analytic solution at the ticks.
ChannelTrace Trace(const UnicycleState& z0, const Slot& slot, const ControllerOptions& options,
                   double dt, double duration, Feedback feedback) {
  const bool continuous_feedback = feedback == Feedback::kContinuous;
  VirtualStructure vs = ChapterTwoLeaders();
  const FormationController2D controller(options);
  ControllerState state = FormationController2D::Start(slot);
  UnicycleState z = z0;
  ChannelTrace tr;
  auto law = [&](const UnicycleState& s, const VirtualStructure& at) {
    const HoldInterval hold{at.state().t, feedback == Feedback::kHeldDesigned ? dt : 0.0};
    const ControlOutput out =
        controller.Compute(state, s, ComputeLeaderGeometry(at.Snapshot().leaders), hold, &state);
    if (out.mode != ControlMode::kFeedbackLinearization) tr.regular = false;
    return out;
  };
  auto add = [](const UnicycleState& a, const UnicycleState& k, double h) {
    return UnicycleState{a.x + h * k.x, a.y + h * k.y, a.theta + h * k.theta, a.v + h * k.v};
  };
  const long steps = std::lround(duration / dt);
  for (long k = 0; k <= steps; ++k) {
    const double t = static_cast<double>(k) * dt;
    const ControlOutput out = law(z, vs);
    if (k == 0) {
      tr.e_l0 = out.errors.e_l;
      tr.e_l_dot0 = out.errors.e_l_dot;
      tr.e_t0 = out.errors.e_theta;
      tr.e_t_dot0 = out.errors.e_theta_dot;
    }
    const double ref_l = ClosedLoopError(options.gains.distance, tr.e_l0, tr.e_l_dot0, t);
    const double ref_t = ClosedLoopError(options.gains.angle, tr.e_t0, tr.e_t_dot0, t);
    tr.max_dev_l = std::max(tr.max_dev_l, std::abs(out.errors.e_l - ref_l));
    tr.max_dev_t = std::max(tr.max_dev_t, std::abs(out.errors.e_theta - ref_t));
    tr.max_e_t = std::max(tr.max_e_t, out.errors.e_theta);
    tr.min_e_t = std::min(tr.min_e_t, out.errors.e_theta);
    if (continuous_feedback) {
      VirtualStructure mid = vs;
      mid.Step(dt / 2);
      VirtualStructure end = vs;
      end.Step(dt);
      const UnicycleState k1 = UnicycleDerivative(z, out.input);
      const UnicycleState z2 = add(z, k1, dt / 2);
      const UnicycleState k2 = UnicycleDerivative(z2, law(z2, mid).input);
      const UnicycleState z3 = add(z, k2, dt / 2);
      const UnicycleState k3 = UnicycleDerivative(z3, law(z3, mid).input);
      const UnicycleState z4 = add(z, k3, dt);
      const UnicycleState k4 = UnicycleDerivative(z4, law(z4, end).input);
      z = UnicycleState{z.x + dt / 6 * (k1.x + 2 * k2.x + 2 * k3.x + k4.x),
                        z.y + dt / 6 * (k1.y + 2 * k2.y + 2 * k3.y + k4.y),
                        z.theta + dt / 6 * (k1.theta + 2 * k2.theta + 2 * k3.theta + k4.theta),
                        z.v + dt / 6 * (k1.v + 2 * k2.v + 2 * k3.v + k4.v)};
    } else {
      z = StepUnicycleRk4(z, out.input, dt);
    }
    vs.Step(dt);
  }
  return tr;
}

TEST(FormationControllerTest, EachChannelFollowsTheDesignedLinearDynamics) {
  ControllerOptions options;  // lambda 0.5, gamma 0.4 on both channels (Table I run)
  // Table I agent 1 in its Table II slot: v stays well away from 0.
  const ChannelTrace tr =
      Trace({23, -32, 1.2, 10}, {10, kPi / 6}, options, 1e-3, 30.0, Feedback::kContinuous);
  ASSERT_TRUE(tr.regular);
  EXPECT_LT(tr.max_dev_l, 1e-6 * std::abs(tr.e_l0));
  EXPECT_LT(tr.max_dev_t, 1e-6 * std::abs(tr.e_t0));
}

TEST(FormationControllerTest, DistinctGainsPerChannelAreHonoured) {
  ControllerOptions options;
  options.gains.distance = {0.9, 0.3};
  options.gains.angle = {0.6, 1.1};
  const ChannelTrace tr =
      Trace({5, -40, 0.3, 6}, {8, -kPi / 2}, options, 1e-3, 20.0, Feedback::kContinuous);
  ASSERT_TRUE(tr.regular);
  EXPECT_LT(tr.max_dev_l, 1e-6 * std::abs(tr.e_l0));
  EXPECT_LT(tr.max_dev_t, 1e-6 * std::abs(tr.e_t0));
}

// An agent whose angular error passes through +-pi: on a continuous branch the error
// keeps following the analytic solution; a wrapped error would restart the transient.
TEST(FormationControllerTest, ThetaBranchIsContinuousThroughPi) {
  ControllerOptions options;
  // Slot at alpha = 0 (VL2 is east of VL1 at t = 0, so phi_v = 0): the agent starts at
  // angle -3 rad about VL1, moving clockwise at 8 m/s, so e_theta(0) = -3 and e_theta'(0)
  // < 0 drive the error past -pi before it decays.
  const Eigen::Vector2d p0 = Eigen::Vector2d(-10, -20) + 10.0 * Heading(-3.0);
  const UnicycleState z0{p0.x(), p0.y(), -3.0 - kPi / 2, 8};
  const ChannelTrace tr = Trace(z0, {10, 0.0}, options, 1e-3, 30.0, Feedback::kContinuous);
  ASSERT_TRUE(tr.regular);
  ASSERT_LT(tr.min_e_t, -kPi) << "premise: the error must cross -pi";
  EXPECT_LT(tr.max_dev_t, 1e-6 * std::abs(tr.e_t0));
}

// The law designed for the hold (math.md section 8): at dt = 0.01 s, sampled and held,
// each channel follows the analytic solution at the ticks to 1e-6 of its initial error,
// as the continuous-time loop does above at dt = 0.001 s.
TEST(FormationControllerTest, HoldLawFollowsTheAnalyticSolutionAtTheTicks) {
  ControllerOptions options;  // law: hold
  const ChannelTrace tr =
      Trace({23, -32, 1.2, 10}, {10, kPi / 6}, options, 0.01, 30.0, Feedback::kHeldDesigned);
  ASSERT_TRUE(tr.regular);
  EXPECT_LT(tr.max_dev_l, 1e-6 * std::abs(tr.e_l0));
  EXPECT_LT(tr.max_dev_t, 1e-6 * std::abs(tr.e_t0));
  std::printf("hold dt 0.01: dev_l %.3g  dev_t %.3g (relative)\n", tr.max_dev_l / std::abs(tr.e_l0),
              tr.max_dev_t / std::abs(tr.e_t0));
}

TEST(FormationControllerTest, HoldLawHonoursDistinctGainsPerChannel) {
  ControllerOptions options;
  options.gains.distance = {0.9, 0.3};
  options.gains.angle = {0.6, 1.1};
  const ChannelTrace tr =
      Trace({5, -40, 0.3, 6}, {8, -kPi / 2}, options, 0.01, 20.0, Feedback::kHeldDesigned);
  ASSERT_TRUE(tr.regular);
  EXPECT_LT(tr.max_dev_l, 1e-6 * std::abs(tr.e_l0));
  EXPECT_LT(tr.max_dev_t, 1e-6 * std::abs(tr.e_t0));
  std::printf("hold dt 0.01 gains: dev_l %.3g  dev_t %.3g (relative)\n",
              tr.max_dev_l / std::abs(tr.e_l0), tr.max_dev_t / std::abs(tr.e_t0));
}

// Eq. 2.9 with the input held over each step (today's law, `law: continuous`): the
// deviation from the designed dynamics is a discretisation effect, first order in dt, so
// it halves with dt.
TEST(FormationControllerTest, HeldInputDeviationIsFirstOrderInDt) {
  ControllerOptions options;
  options.law = ControlLaw::kContinuous;
  const UnicycleState z0{23, -32, 1.2, 10};
  const ChannelTrace coarse =
      Trace(z0, {10, kPi / 6}, options, 2e-3, 20.0, Feedback::kHeldContinuous);
  const ChannelTrace fine =
      Trace(z0, {10, kPi / 6}, options, 1e-3, 20.0, Feedback::kHeldContinuous);
  ASSERT_TRUE(coarse.regular && fine.regular);
  const double ratio = coarse.max_dev_l / fine.max_dev_l;
  EXPECT_GT(ratio, 1.8);
  EXPECT_LT(ratio, 2.2);
  EXPECT_LT(fine.max_dev_l, 1e-4 * std::abs(fine.e_l0));
}

TEST(FormationControllerTest, ZeroSpeedFallbackIsReportedAndBounded) {
  ControllerOptions options;
  options.standstill.enabled = false;
  const FormationController2D controller(options);
  ControllerState state = FormationController2D::Start({10, kPi / 6});
  VirtualLeaders l;
  l.vl1.p = {0, 0};
  l.vl2.p = {10, 0};
  const ControlOutput out =
      controller.Compute(state, {30, 40, 0.5, 0.0}, ComputeLeaderGeometry(l), &state);
  EXPECT_EQ(out.mode, ControlMode::kLowSpeedFallback);
  EXPECT_TRUE(std::isfinite(out.input.omega) && std::isfinite(out.input.u));
  EXPECT_LE(std::abs(out.input.omega), options.fallback_omega_max);
  EXPECT_LE(std::abs(out.input.u), options.fallback_accel_max);
}

TEST(FormationControllerTest, AgentOnVl1FallbackIsReportedAndBrakes) {
  ControllerOptions options;
  options.standstill.enabled = false;
  const FormationController2D controller(options);
  ControllerState state = FormationController2D::Start({10, kPi / 6});
  VirtualLeaders l;
  l.vl1.p = {1, 1};
  l.vl2.p = {11, 1};
  const ControlOutput out =
      controller.Compute(state, {1, 1, 0.0, 2.0}, ComputeLeaderGeometry(l), &state);
  EXPECT_EQ(out.mode, ControlMode::kAtLeaderFallback);
  EXPECT_EQ(out.input.omega, 0.0);
  EXPECT_LT(out.input.u, 0.0);
  EXPECT_TRUE(std::isfinite(out.errors.e_theta));
}

TEST(FormationControllerTest, ZeroSpeedSwitchesToThePolarController) {
  const FormationController2D controller(ControllerOptions{});
  ControllerState state = FormationController2D::Start({10, kPi / 6});
  VirtualLeaders l;
  l.vl2.p = {10, 0};
  const ControlOutput out =
      controller.Compute(state, {30, 40, 0.5, 0.0}, ComputeLeaderGeometry(l), &state);
  EXPECT_EQ(out.mode, ControlMode::kPolar);
  EXPECT_TRUE(std::isfinite(out.input.omega) && std::isfinite(out.input.u));
}

// A stationary formation (VS at rest) built from agents at rest and held: the agents
// start in the standstill controller, may hand over to feedback linearization while they
// drive and back when they stop, but never chatter; inputs stay bounded.
TEST(FormationControllerTest, StationaryFormationIsReachedFromRestWithoutChattering) {
  VirtualStructureParams p;
  p.vl2_distance = 10;
  p.frame_mode = FrameMode::kRate;  // Omega = 0, speed 0: the VS at rest
  VirtualStructureState s;
  s.position = {0, 0};
  const LeaderGeometry g = ComputeLeaderGeometry(VirtualStructure(p, s).Snapshot().leaders);
  const ControllerOptions options;
  const double dt = 0.01;
  for (int i = 0; i < 6; ++i) {
    const Slot slot{10, kPi / 6 + i * kPi / 3};
    const FormationController2D controller(options);
    ControllerState state = FormationController2D::Start(slot);
    UnicycleState z{-20.0 + 8.0 * i, 25.0 - 9.0 * i, 0.7 * i - 2.0, 0.0};
    int switches = 0;
    ControlMode previous = ControlMode::kPolar;
    double max_omega = 0, max_u = 0, variation = 0;
    UnicycleInput last{};
    ControlOutput out;
    for (int k = 0; k < 12000; ++k) {  // 120 s
      out = controller.Compute(state, z, g, &state);
      if (k == 0) {
        EXPECT_EQ(out.mode, ControlMode::kPolar) << "agent " << i;
      }
      if (out.mode != previous) ++switches;
      previous = out.mode;
      max_omega = std::max(max_omega, std::abs(out.input.omega));
      max_u = std::max(max_u, std::abs(out.input.u));
      if (k > 0)
        variation += std::abs(out.input.omega - last.omega) + std::abs(out.input.u - last.u);
      last = out.input;
      z = StepUnicycleRk4(z, out.input, dt);
    }
    EXPECT_LT(out.pos_err, 0.05) << "agent " << i;
    EXPECT_LT(std::abs(z.v), 0.05) << "agent " << i << " is held, not driving on";
    EXPECT_LE(switches, 4) << "agent " << i;
    const PolarGains& pg = options.standstill.gains;
    EXPECT_LE(max_omega, 2 * kPi * pg.k1 * pg.M + pg.k2 * pg.M + 1e-9) << "agent " << i;
    EXPECT_LT(max_u, 10.0) << "agent " << i;
    EXPECT_LT(variation, 200.0) << "agent " << i;  // no chattering in the inputs
  }
}

TEST(FormationControllerTest, CoincidentLeadersAreReported) {
  const FormationController2D controller(ControllerOptions{});
  ControllerState state = FormationController2D::Start({10, 0});
  const ControlOutput out =
      controller.Compute(state, {5, 5, 0.0, 1.0}, ComputeLeaderGeometry(VirtualLeaders{}), &state);
  EXPECT_EQ(out.mode, ControlMode::kNoLeaders);
  EXPECT_TRUE(std::isfinite(out.input.u));
}

TEST(FormationControllerTest, RejectsInvalidOptions) {
  ControllerOptions bad;
  bad.gains.angle.lambda = -1;
  EXPECT_THROW(FormationController2D{bad}, std::invalid_argument);
  EXPECT_THROW(FormationController2D::Start({0.0, 0}), std::invalid_argument);
  EXPECT_THROW(FormationController2D::Start({1.0, std::nan("")}), std::invalid_argument);
}

TEST(FormationControllerTest, ModeNamesRoundTrip) {
  for (std::uint8_t v = 0; v <= 4; ++v) {
    const auto mode = ControlModeFromValue(v);
    ASSERT_TRUE(mode.has_value());
    EXPECT_EQ(ControlModeFromName(ControlModeName(*mode)), mode);
  }
  EXPECT_FALSE(ControlModeFromValue(200).has_value());
  EXPECT_FALSE(ControlModeFromName("bogus").has_value());
}

}  // namespace
}  // namespace swarm

namespace swarm {
namespace {

TEST(InputLimitsTest, OutputsStayWithinTheLimitsAndSaturationIsReported) {
  ControllerOptions options;
  options.limits.omega_max = 0.5;
  options.limits.u_max = 1.0;
  options.limits.v_min = 0.5;
  options.limits.v_max = 6.0;
  VirtualStructure vs = ChapterTwoLeaders();
  const FormationController2D controller(options);
  ControllerState state = FormationController2D::Start({10, kPi / 6});
  UnicycleState z{23, -32, 1.2, 5};
  bool saw_saturation = false;
  for (int k = 0; k < 60000; ++k) {
    const ControlOutput out =
        controller.Compute(state, z, ComputeLeaderGeometry(vs.Snapshot().leaders), &state);
    ASSERT_LE(std::abs(out.input.omega), 0.5);
    ASSERT_LE(std::abs(out.input.u), 1.0);
    saw_saturation = saw_saturation || out.saturated;
    z = StepUnicycleRk4(z, out.input, 1e-3);
    vs.Step(1e-3);
    ASSERT_GE(z.v, 0.5 - 1e-9) << "k " << k;
    ASSERT_LE(z.v, 6.0 + 1e-9) << "k " << k;
  }
  EXPECT_TRUE(saw_saturation);
}

TEST(InputLimitsTest, UnlimitedByDefaultAndInvalidLimitsAreRejected) {
  EXPECT_TRUE(InputLimits{}.Unlimited());
  ControllerOptions bad;
  bad.limits.v_min = 3;
  bad.limits.v_max = 2;
  EXPECT_THROW(FormationController2D{bad}, std::invalid_argument);
  bad = ControllerOptions{};
  bad.limits.omega_max = 0;
  EXPECT_THROW(FormationController2D{bad}, std::invalid_argument);
}

}  // namespace
}  // namespace swarm
