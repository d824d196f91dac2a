#include "agent/control/input_disturbance.h"

#include <cmath>

namespace swarm {
namespace {

// SplitMix64 finaliser: a well-mixed 64-bit hash, so neighbouring (agent, slot) inputs
// give independent-looking draws.
std::uint64_t Mix(std::uint64_t x) {
  x += 0x9E3779B97F4A7C15ull;
  x = (x ^ (x >> 30)) * 0xBF58476D1CE4E5B9ull;
  x = (x ^ (x >> 27)) * 0x94D049BB133111EBull;
  return x ^ (x >> 31);
}

// Uniform in [-1, 1) from 53 random bits.
double UniformSigned(std::uint64_t bits) {
  return 2.0 * static_cast<double>(bits >> 11) * (1.0 / 9007199254740992.0) - 1.0;
}

double ChannelValue(const ChannelDisturbance& c, std::uint64_t seed, int agent_id, int channel,
                    double t) {
  double value = c.bias;
  if (c.amplitude != 0.0) value += c.amplitude * std::sin(c.frequency * t + c.phase);
  if (c.random > 0.0) {
    // Slot index of t; the small offset keeps t = k * period (up to rounding) in slot k.
    const auto slot = static_cast<std::int64_t>(std::floor(t / c.random_period + 1e-9));
    std::uint64_t h = Mix(seed);
    h = Mix(h ^ static_cast<std::uint64_t>(agent_id));
    h = Mix(h ^ static_cast<std::uint64_t>(channel));
    h = Mix(h ^ static_cast<std::uint64_t>(slot));
    value += c.random * UniformSigned(h);
  }
  return value;
}

// The channel numbers the draws hash (see the header): fixed, so a run's noise never
// depends on which channels are set.
constexpr int kOmegaChannel = 0;
constexpr int kUChannel = 1;
constexpr int kTauChannel = 2;

}  // namespace

double ChannelDisturbance::Bound() const { return std::abs(bias) + std::abs(amplitude) + random; }

double InputDisturbance::NormBound() const {
  // Without tau the two-argument hypot, the number the 2D runs have always been checked by.
  if (tau.Zero()) return std::hypot(omega.Bound(), u.Bound());
  return std::hypot(omega.Bound(), tau.Bound(), u.Bound());
}

UnicycleInput DisturbanceAt(const InputDisturbance& d, int agent_id, double t) {
  return {ChannelValue(d.omega, d.seed, agent_id, kOmegaChannel, t),
          ChannelValue(d.u, d.seed, agent_id, kUChannel, t)};
}

Unicycle3DInput DisturbanceAt3D(const InputDisturbance& d, int agent_id, double t) {
  return {ChannelValue(d.omega, d.seed, agent_id, kOmegaChannel, t),
          ChannelValue(d.tau, d.seed, agent_id, kTauChannel, t),
          ChannelValue(d.u, d.seed, agent_id, kUChannel, t)};
}

}  // namespace swarm
