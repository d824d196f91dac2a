#include "agent/control/sensor_footprint.h"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>
#include <vector>

#include "agent/control/geometry.h"

namespace swarm {
namespace {

// Fig. 16's sensor: gamma = pi/2, L = 8..12 m, axis to the left of the heading.
SensorParams Fig16Sensor() { return SensorParams{kPi / 2, 8.0, 12.0, kPi / 2}; }

// ---------------------------------------------------------------- validation

TEST(SensorParamsValidation, DefaultsAreValid) { EXPECT_TRUE(ValidateSensorParams({}).empty()); }

TEST(SensorParamsValidation, EachRuleNamesKeyValueAndRule) {
  auto only_error = [](SensorParams s) {
    const auto e = ValidateSensorParams(s);
    EXPECT_EQ(e.size(), 1u);
    return e.empty() ? std::string() : e.front();
  };
  SensorParams s = Fig16Sensor();
  s.gamma = 0.0;
  EXPECT_EQ(only_error(s), "sensor.gamma = 0: must be in (0, 2 pi)");
  s.gamma = kTwoPi;
  EXPECT_NE(only_error(s).find("sensor.gamma = 6.28"), std::string::npos);
  s = Fig16Sensor();
  s.l_min = -1.0;
  EXPECT_EQ(only_error(s), "sensor.l_min = -1: must be finite and >= 0");
  s = Fig16Sensor();
  s.l_max = 8.0;
  EXPECT_EQ(only_error(s), "sensor.l_max = 8: must be > l_min (8)");
  s = Fig16Sensor();
  s.l_max = std::numeric_limits<double>::infinity();
  EXPECT_EQ(only_error(s), "sensor.l_max = inf: must be finite and > 0");
  s = Fig16Sensor();
  s.mount_angle = std::numeric_limits<double>::quiet_NaN();
  EXPECT_EQ(only_error(s), "sensor.mount_angle = nan: must be finite");
}

// ---------------------------------------------------------------- detection (eq. 4.6)

TEST(Detects, TargetStraightLeftIsSeenRightIsNot) {
  const SensorParams s = Fig16Sensor();
  const Eigen::Vector2d agent(0, 0);
  EXPECT_TRUE(Detects(agent, 0.0, {0, 10}, s));    // heading +x: left is +y
  EXPECT_FALSE(Detects(agent, 0.0, {0, -10}, s));  // right
  EXPECT_FALSE(Detects(agent, 0.0, {10, 0}, s));   // ahead
  EXPECT_FALSE(Detects(agent, 0.0, {-10, 0}, s));  // behind
  // Heading north: the left is west.
  EXPECT_TRUE(Detects(agent, kPi / 2, {-10, 0}, s));
  EXPECT_FALSE(Detects(agent, kPi / 2, {0, 10}, s));
  // Away from the origin too.
  EXPECT_TRUE(Detects({5, -3}, kPi, {5, -13}, s));  // heading -x: left is -y
}

TEST(Detects, RangeLimitsAreInclusive) {
  const SensorParams s = Fig16Sensor();
  const Eigen::Vector2d agent(1, 2);
  EXPECT_TRUE(Detects(agent, 0.0, agent + Eigen::Vector2d(0, 8.0), s));
  EXPECT_TRUE(Detects(agent, 0.0, agent + Eigen::Vector2d(0, 12.0), s));
  EXPECT_FALSE(Detects(agent, 0.0, agent + Eigen::Vector2d(0, 7.999), s));   // too close
  EXPECT_FALSE(Detects(agent, 0.0, agent + Eigen::Vector2d(0, 12.001), s));  // too far
  EXPECT_FALSE(Detects(agent, 0.0, agent, s));
  SensorParams from_zero = s;
  from_zero.l_min = 0.0;
  EXPECT_TRUE(Detects(agent, 0.0, agent, from_zero));
}

TEST(Detects, HalfAngleEdges) {
  for (double gamma : {0.4, kPi / 2, 3.0, 5.0}) {
    SCOPED_TRACE("gamma " + std::to_string(gamma));
    SensorParams s = Fig16Sensor();
    s.gamma = gamma;
    const double heading = 0.7;
    const double axis = heading + kPi / 2;
    for (double side : {-1.0, 1.0}) {
      const double inside = axis + side * (gamma / 2 - 1e-9);
      const double outside = axis + side * (gamma / 2 + 1e-9);
      EXPECT_TRUE(Detects({0, 0}, heading, 10.0 * Heading(inside), s));
      EXPECT_FALSE(Detects({0, 0}, heading, 10.0 * Heading(outside), s));
      EXPECT_NEAR(SeparationAngle({0, 0}, heading, 10.0 * Heading(inside), s),
                  side * (gamma / 2 - 1e-9), 1e-12);
    }
  }
}

TEST(SeparationAngle, IsEquation46OnTheCircle) {
  // UAV on slot alpha of a circle of radius d about the target, frame angle Theta, heading
  // th: beta = pi/2 - th + Theta + alpha (eq. 4.6), wrapped.
  const SensorParams s = Fig16Sensor();
  const Eigen::Vector2d target(3, -4);
  for (double theta : {-2.0, 0.0, 0.4}) {
    for (double alpha : {kPi / 6, 5 * kPi / 6, -kPi / 2}) {
      for (double th : {-3.0, -0.5, 1.0, 2.9}) {
        const Eigen::Vector2d agent = target + 10.0 * Heading(theta + alpha);
        EXPECT_NEAR(SeparationAngle(agent, th, target, s), WrapAngle(kPi / 2 - th + theta + alpha),
                    1e-12);
      }
    }
  }
}

// ---------------------------------------------------------------- outline

TEST(FootprintPolygon, IsTheAnnularSector) {
  const SensorParams s = Fig16Sensor();
  const Eigen::Vector2d agent(2, 1);
  const double heading = 0.3;
  const auto outline = FootprintPolygon(agent, heading, s, 9);
  ASSERT_EQ(outline.size(), 18u);
  for (std::size_t k = 0; k < outline.size(); ++k) {
    const Eigen::Vector2d r = outline[k] - agent;
    EXPECT_NEAR(r.norm(), k < 9 ? 12.0 : 8.0, 1e-12) << k;
    EXPECT_LE(std::abs(WrapAngle(AngleOf(r) - heading - kPi / 2)), kPi / 4 + 1e-12) << k;
  }
  // The middle of the outer arc lies on the axis; the arcs start and end on the edges.
  EXPECT_NEAR(WrapAngle(AngleOf(outline[4] - agent) - (heading + kPi / 2)), 0.0, 1e-12);
  EXPECT_NEAR(WrapAngle(AngleOf(outline[0] - agent) - (heading + kPi / 4)), 0.0, 1e-12);
  EXPECT_NEAR(WrapAngle(AngleOf(outline[17] - agent) - (heading + kPi / 4)), 0.0, 1e-12);

  SensorParams from_zero = s;
  from_zero.l_min = 0.0;
  const auto wedge = FootprintPolygon(agent, heading, from_zero, 5);
  ASSERT_EQ(wedge.size(), 6u);
  EXPECT_NEAR((wedge.back() - agent).norm(), 0.0, 1e-15);
  EXPECT_THROW(FootprintPolygon(agent, heading, s, 1), std::invalid_argument);
}

// ---------------------------------------------------------------- coverage tally

TEST(CoverageTracker, FractionAndLongestGapOfASequence) {
  CoverageTracker tracker(0.1);
  EXPECT_EQ(tracker.CoverageFraction(), 0.0);
  EXPECT_TRUE(std::isnan(tracker.LongestGapStartS()));
  // seen x5, unseen x3 (t = 0.5..0.7), seen x2, unseen x4 still open at the end (t = 1.0..1.3)
  const std::vector<bool> seen = {true,  true, true, true,  true,  false, false,
                                  false, true, true, false, false, false, false};
  for (std::size_t k = 0; k < seen.size(); ++k)
    tracker.Observe(0.1 * static_cast<double>(k), seen[k]);
  EXPECT_EQ(tracker.Ticks(), 14);
  EXPECT_DOUBLE_EQ(tracker.CoverageFraction(), 7.0 / 14.0);
  EXPECT_NEAR(tracker.LongestGapS(), 0.4, 1e-12);
  EXPECT_NEAR(tracker.LongestGapStartS(), 1.0, 1e-12);
  EXPECT_NEAR(tracker.TotalTimeS(), 1.4, 1e-12);
}

TEST(CoverageTracker, FirstOfEqualGapsIsKeptAndFullCoverageHasNoGap) {
  CoverageTracker tracker(0.5);
  const std::vector<bool> seen = {false, false, true, false, false, true};
  for (std::size_t k = 0; k < seen.size(); ++k)
    tracker.Observe(0.5 * static_cast<double>(k), seen[k]);
  EXPECT_NEAR(tracker.LongestGapS(), 1.0, 1e-12);
  EXPECT_NEAR(tracker.LongestGapStartS(), 0.0, 1e-12);
  EXPECT_DOUBLE_EQ(tracker.CoverageFraction(), 2.0 / 6.0);

  CoverageTracker always(0.01);
  for (int k = 0; k < 100; ++k) always.Observe(0.01 * k, true);
  EXPECT_DOUBLE_EQ(always.CoverageFraction(), 1.0);
  EXPECT_EQ(always.LongestGapS(), 0.0);
}

TEST(CoverageTracker, RejectsBadStepAndTime) {
  EXPECT_THROW(CoverageTracker(0.0), std::invalid_argument);
  EXPECT_THROW(CoverageTracker(-0.1), std::invalid_argument);
  EXPECT_THROW(CoverageTracker(std::numeric_limits<double>::quiet_NaN()), std::invalid_argument);
  CoverageTracker tracker(0.1);
  tracker.Observe(1.0, true);
  EXPECT_THROW(tracker.Observe(1.0, true), std::invalid_argument);  // not later
  EXPECT_THROW(tracker.Observe(0.5, true), std::invalid_argument);
  EXPECT_THROW(tracker.Observe(std::numeric_limits<double>::infinity(), true),
               std::invalid_argument);
  EXPECT_EQ(tracker.Ticks(), 1);
}

}  // namespace
}  // namespace swarm
