#include "sim/runner/agent_batch.h"

#include <immintrin.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>

#include "agent/control/geometry.h"
#include "agent/control/lane_math.h"
#include "agent/control/robust_redesign.h"
#include "agent/control/sensor_footprint.h"

namespace swarm {

// The agents' fields, each padded_ long. A lane past count_ (the last block's padding)
// repeats the last agent, so it computes finite numbers that are never reported.
struct AgentBatch2D::Arrays {
  // Plant (eq. 2.5).
  std::vector<double> x, y, theta, v;
  // Slot.
  std::vector<double> d, alpha;
  // ControllerState: the e_theta branch (has_branch 1 once set), the standstill
  // hysteresis (polar 1 while the polar law is in force), the hold's designed_until and
  // deviations (math.md 8.3, 8.5).
  std::vector<double> branch, has_branch, polar, designed_until;
  std::vector<double> dev_l1, dev_l2, dev_t1, dev_t2;

  explicit Arrays(std::size_t n)
      : x(n),
        y(n),
        theta(n),
        v(n),
        d(n, 1.0),
        alpha(n),
        branch(n),
        has_branch(n),
        polar(n),
        designed_until(n, std::numeric_limits<double>::quiet_NaN()),
        dev_l1(n),
        dev_l2(n),
        dev_t1(n),
        dev_t2(n) {}
};

struct AgentBatch2D::Tick {
  const LeaderGeometry* leaders = nullptr;
  double t = 0.0, dt = 0.0;
  bool report = false;
  bool designing = false;  // the law designed for the hold runs this step
  // The shared memory before this step's sample: what a per-agent lane's law starts from
  // (its Compute adds the sample itself, as every agent's does).
  const ControllerState::Hold* memory_before = nullptr;
  // VL1 and phi_v predicted at t + dt (math.md 8.4), designing only.
  PredictedPoint<Eigen::Vector2d> vl1_next{};
  PredictedPoint<double> phi_next{};
};

std::string AgentBatchRefusal(const Scenario& scenario) {
  if (scenario.model != AgentModel::k2D) {
    return "the batch lays out 2D agents only (this run's model is " +
           std::string(AgentModelName(scenario.model)) + "): use the per-agent path";
  }
  return {};
}

bool AgentBatchVectorized() {
  return __builtin_cpu_supports("avx2") && __builtin_cpu_supports("fma");
}

namespace {

#pragma GCC push_options
#pragma GCC target("avx2,fma")

// Four lanes of doubles with GCC's vector operators, and the lane masks its comparisons
// give (all bits set where true).
using V = __m256d;
typedef long M __attribute__((vector_size(32)));

extern "C" {
// glibc's libmvec, 4 lanes (AVX2): at most 4 ulp from the correctly rounded result.
__m256d _ZGVdN4v_sin(__m256d x);
__m256d _ZGVdN4v_cos(__m256d x);
__m256d _ZGVdN4vv_atan2(__m256d y, __m256d x);
}

inline V Broadcast(double x) { return V{x, x, x, x}; }
inline V Load(const std::vector<double>& a, std::size_t i) { return _mm256_loadu_pd(a.data() + i); }
inline void Store(std::vector<double>& a, std::size_t i, V x) { _mm256_storeu_pd(a.data() + i, x); }
inline V Sin(V x) { return _ZGVdN4v_sin(x); }
inline V Cos(V x) { return _ZGVdN4v_cos(x); }
inline V Atan2(V y, V x) { return _ZGVdN4vv_atan2(y, x); }
inline V Sqrt(V x) { return _mm256_sqrt_pd(x); }
inline V Abs(V x) { return x < 0.0 ? -x : x; }
inline V Select(M m, V a, V b) { return m ? a : b; }
inline int Bits(M m) { return _mm256_movemask_pd(__builtin_bit_cast(V, m)); }
// std::clamp(x, lo, hi).
inline V Clamp(V x, V lo, V hi) { return x < lo ? lo : (hi < x ? hi : x); }

// WrapAngle: remainder(a, 2 pi) to [-pi, pi] (a - n 2 pi is exact with n rounded to the
// nearest, ties to even, as remainder's), then -pi to pi.
inline V Wrap(V a) {
  const V n = _mm256_round_pd(a * (1.0 / kTwoPi), _MM_FROUND_TO_NEAREST_INT | _MM_FROUND_NO_EXC);
  const V w = _mm256_fnmadd_pd(n, Broadcast(kTwoPi), a);
  return Select(w <= -kPi, w + kTwoPi, w);
}

struct Lanes2 {
  V x, y;
};

// One channel's HoldChannelDesign, broadcast.
struct ChannelLanes {
  V phi11, phi12, phi21, phi22, s21, s22, c1, c2, gamma1, gamma2, gain, inv_gain, kd1, kd2, dt;
  explicit ChannelLanes(const HoldChannelDesign& d)
      : phi11(Broadcast(d.phi11)),
        phi12(Broadcast(d.phi12)),
        phi21(Broadcast(d.phi21)),
        phi22(Broadcast(d.phi22)),
        s21(Broadcast(d.s21)),
        s22(Broadcast(d.s22)),
        c1(Broadcast(d.c1)),
        c2(Broadcast(d.c2)),
        gamma1(Broadcast(d.gamma1)),
        gamma2(Broadcast(d.gamma2)),
        gain(Broadcast(d.gain)),
        inv_gain(Broadcast(d.inv_gain)),
        kd1(Broadcast(d.kd1)),
        kd2(Broadcast(d.kd2)),
        dt(Broadcast(d.dt)) {}
  Lanes2 Designed(V e, V e_dot) const { return {e, s21 * e + s22 * e_dot}; }
  Lanes2 Map(Lanes2 y) const { return {phi11 * y.x + phi12 * y.y, phi21 * y.x + phi22 * y.y}; }
  V Matched(Lanes2 y) const { return c1 * y.x + c2 * y.y; }
  V DeviationTarget(Lanes2 d) const { return Matched(Map(d)) - gain * (kd1 * d.x + kd2 * d.y); }
  V Combination(V e, V e_dot) const { return gamma1 * e + gamma2 * e_dot; }
  V HeldAcceleration(V e, V e_dot, V target) const {
    return (target - gamma1 * (e + e_dot * dt) - gamma2 * e_dot) * inv_gain;
  }
};

// The plant's RK4 step under a held input (StepUnicycleRk4), with cos/sin of theta given
// and those of theta + omega dt returned (by the same rotation the step uses).
struct Rk4Lanes {
  V x, y, theta, v, c1, s1;
};
// HalfTurnSinCos (agent/control/lane_math.h), lane by lane.
inline void HalfTurnSinCos(V x, V& sin_x, V& cos_x) {
  const V z = x * x;
  sin_x =
      x + x * z *
              (kSinTaylor[0] +
               z * (kSinTaylor[1] + z * (kSinTaylor[2] + z * (kSinTaylor[3] + z * kSinTaylor[4]))));
  cos_x = 1.0 - 0.5 * z +
          z * z * (kCosTaylor[0] + z * (kCosTaylor[1] + z * (kCosTaylor[2] + z * kCosTaylor[3])));
  const M large = !(Abs(x) <= kSmallAngle);
  if (Bits(large) != 0) {
    sin_x = Select(large, Sin(x), sin_x);
    cos_x = Select(large, Cos(x), cos_x);
  }
}

inline Rk4Lanes StepRk4(V x, V y, V theta, V v, V c0, V s0, V omega, V u, double dt) {
  const double half = 0.5 * dt;
  V sh, ch;
  HalfTurnSinCos(omega * half, sh, ch);
  const V cm = c0 * ch - s0 * sh;
  const V sm = s0 * ch + c0 * sh;
  const V c1 = cm * ch - sm * sh;
  const V s1 = sm * ch + cm * sh;
  const V vm = v + u * half;
  const V v1 = v + u * dt;
  const double w = dt / 6.0;
  Rk4Lanes next;
  next.x = x + w * (v * c0 + 4.0 * vm * cm + v1 * c1);
  next.y = y + w * (v * s0 + 4.0 * vm * sm + v1 * s1);
  next.theta = theta + omega * dt;
  next.v = v1;
  next.c1 = c1;
  next.s1 = s1;
  return next;
}

// What the kernel needs of the options, broadcast once per range.
struct KernelParams {
  const ControllerOptions* o;
  V singular_rho2, on_leader_rho2, singular_speed, enter_speed;
  // eq. 2.9's gains.
  V kl1, kl0, kt1, kt0;
  // Robust term (eq. 3.6-3.12): P's second rows per channel, weighted, and rho / (1 - k).
  V pl10, pl11, pt10, pt11, robust_scale, robust_epsilon;
  explicit KernelParams(const ControllerOptions& options) : o(&options) {
    const double singular = options.singular_distance * options.singular_distance;
    singular_rho2 = Broadcast(singular);
    on_leader_rho2 = Broadcast(4.0 * singular);
    singular_speed = Broadcast(options.singular_speed);
    enter_speed = Broadcast(options.standstill.enter_speed);
    const ChannelGains& gl = options.gains.distance;
    const ChannelGains& gt = options.gains.angle;
    kl1 = Broadcast(-(gl.gamma + gl.lambda));
    kl0 = Broadcast(gl.gamma * gl.lambda);
    kt1 = Broadcast(-(gt.gamma + gt.lambda));
    kt0 = Broadcast(gt.gamma * gt.lambda);
    const Eigen::Matrix2d pl = options.robust.weight_distance * ChannelLyapunovMatrix(gl);
    const Eigen::Matrix2d pt = options.robust.weight_angle * ChannelLyapunovMatrix(gt);
    pl10 = Broadcast(pl(1, 0));
    pl11 = Broadcast(pl(1, 1));
    pt10 = Broadcast(pt(1, 0));
    pt11 = Broadcast(pt(1, 1));
    robust_scale = Broadcast(options.robust.rho / (1.0 - options.robust.k));
    robust_epsilon = Broadcast(options.robust.epsilon);
  }
};

// What StepBlock reads besides the arrays.
struct BlockContext {
  const AgentBatch2D::Tick* tick;
  const KernelParams* p;
  const ChannelLanes* dl;               // designing only
  const ChannelLanes* dth;              // designing only
  const InputDisturbance* disturbance;  // null: undisturbed
  const std::optional<SensorParams>* sensor;
  std::uint32_t epoch;
  std::size_t count;
};

// Steps the four agents from i. Returns the lanes (bit l: agent i + l) the vector kernel
// does not cover this step; their arrays are left as they were, for the per-agent law.
// The others are committed, and with tick.report their reports written.
template <class ArraysT>
int StepBlock(const BlockContext& c, ArraysT& a, std::size_t i, AgentTickReport* reports) {
  const AgentBatch2D::Tick& k = *c.tick;
  const KernelParams& p = *c.p;
  const ControllerOptions& o = *p.o;
  const LeaderGeometry& g = *k.leaders;
  const double dt = k.dt;

  const V x = Load(a.x, i), y = Load(a.y, i), theta = Load(a.theta, i), v = Load(a.v, i);
  const V d = Load(a.d, i), alpha = Load(a.alpha, i);
  const V c0 = Cos(theta), s0 = Sin(theta);

  // Formation errors, eq. 2.4 / 2.8 (ComputeFormationErrors).
  const V rx = x - g.vl1.p.x(), ry = y - g.vl1.p.y();
  const V rdx = v * c0 - g.vl1.v.x(), rdy = v * s0 - g.vl1.v.y();
  const V rho2 = rx * rx + ry * ry;
  const V r_dot_rd = rx * rdx + ry * rdy;
  const V e_l = rho2 - d * d;
  const V e_l_dot = 2.0 * r_dot_rd;
  const V D = 2.0 * (rdx * rdx + rdy * rdy) - 2.0 * (rx * g.vl1.a.x() + ry * g.vl1.a.y());
  const V r_cross_rd = rx * rdy - ry * rdx;
  const V inv_rho2 = 1.0 / rho2;
  V e_theta = Wrap(Atan2(ry, rx) - g.phi_v - alpha);
  const V e_theta_dot = r_cross_rd * inv_rho2 - g.phi_v_dot;
  const V DD = -(rx * g.vl1.a.y() - ry * g.vl1.a.x()) * inv_rho2 -
               2.0 * r_cross_rd * r_dot_rd * (inv_rho2 * inv_rho2) - g.phi_v_ddot;

  // The modes the kernel leaves to the per-agent law (FormationController2D's order).
  M irregular = rho2 < p.singular_rho2;
  irregular |= Abs(v) < p.singular_speed;
  if (o.standstill.enabled) {
    irregular |= Load(a.polar, i) != 0.0;  // in polar mode: its exit test is the law's
    irregular |= Abs(v) < p.enter_speed;   // entering it
    irregular |= rho2 < p.on_leader_rho2;
  }
  int per_agent = Bits(irregular);
  if (per_agent == 0xF) return per_agent;

  // The e_theta branch (ContinueThetaBranch).
  const V branch = Load(a.branch, i);
  e_theta = Select(Load(a.has_branch, i) != 0.0, branch + Wrap(e_theta - branch), e_theta);

  V omega, u;
  V designed_until = Broadcast(std::numeric_limits<double>::quiet_NaN());
  Lanes2 dev_l{Load(a.dev_l1, i), Load(a.dev_l2, i)};
  Lanes2 dev_t{Load(a.dev_t1, i), Load(a.dev_t2, i)};
  Rk4Lanes predicted{};
  bool predicted_plant = false;
  if (k.designing) {
    // HoldInput (math.md 8.3-8.5).
    const ChannelLanes& dl = *c.dl;
    const ChannelLanes& dth = *c.dth;
    const M entry = !(Abs(Load(a.designed_until, i) - k.t) <= 1e-6 * dt);
    designed_until = Broadcast(k.t + dt);
    const V zero = Broadcast(0.0);
    const Lanes2 d_l{Select(entry, zero, dev_l.x), Select(entry, zero, dev_l.y)};
    const Lanes2 d_t{Select(entry, zero, dev_t.x), Select(entry, zero, dev_t.y)};
    const Lanes2 des_l = dl.Designed(e_l, e_l_dot);
    const Lanes2 des_t = dth.Designed(e_theta, e_theta_dot);
    const Lanes2 y_l{Select(entry, e_l, des_l.x - d_l.x), Select(entry, e_l_dot, des_l.y - d_l.y)};
    const Lanes2 y_t{Select(entry, e_theta, des_t.x - d_t.x),
                     Select(entry, e_theta_dot, des_t.y - d_t.y)};
    const Lanes2 next_l = dl.Map(y_l);
    const Lanes2 next_t = dth.Map(y_t);
    const V target_l = dl.Matched(next_l) + dl.DeviationTarget(d_l);
    const V target_t = dth.Matched(next_t) + dth.DeviationTarget(d_t);

    const V inv_2rho2 = 0.5 * inv_rho2;  // = 0.5 / rho2 to the bit (a power of 2)
    const V inv_v = 1.0 / v;
    auto input_for = [&](V f, V gg, V & w_omega, V & w_u) __attribute__((always_inline)) {
      const V fk = f * inv_2rho2;
      const V ax = fk * rx + gg * -ry;
      const V ay = fk * ry + gg * rx;
      w_omega = (-ax * s0 + ay * c0) * inv_v;
      w_u = ax * c0 + ay * s0;
    };
    input_for(dl.HeldAcceleration(e_l, e_l_dot, target_l) - D,
              dth.HeldAcceleration(e_theta, e_theta_dot, target_t) - DD, omega, u);

    const V p1x = Broadcast(k.vl1_next.p.x()), p1y = Broadcast(k.vl1_next.p.y());
    const V v1x = Broadcast(k.vl1_next.v.x()), v1y = Broadcast(k.vl1_next.v.y());
    Lanes2 chi_l{}, chi_t{};
    auto predict = [&](V w_omega, V w_u) __attribute__((always_inline)) {
      predicted = StepRk4(x, y, theta, v, c0, s0, w_omega, w_u, dt);
      const V r1x = predicted.x - p1x, r1y = predicted.y - p1y;
      const V rd1x = predicted.v * predicted.c1 - v1x;
      const V rd1y = predicted.v * predicted.s1 - v1y;
      const V rho2_1 = r1x * r1x + r1y * r1y;
      chi_l = {rho2_1 - d * d, 2.0 * (r1x * rd1x + r1y * rd1y)};
      chi_t = {e_theta + Wrap(Atan2(r1y, r1x) - k.phi_next.p - alpha - e_theta),
               (r1x * rd1y - r1y * rd1x) / rho2_1 - k.phi_next.v};
      return !(rho2_1 > 0.0);  // ends on VL1: the law's case
    };
    irregular |= predict(omega, u);
    // One correction on the prediction (FormationController2D's kHoldCorrections).
    V dw_omega, dw_u;
    input_for((target_l - dl.Combination(chi_l.x, chi_l.y)) * dl.inv_gain,
              (target_t - dth.Combination(chi_t.x, chi_t.y)) * dth.inv_gain, dw_omega, dw_u);
    omega += dw_omega;
    u += dw_u;
    irregular |= predict(omega, u);
    // HoldDesignApplies: outside the design's regime the per-agent law falls back to
    // eq. 2.9 for the step.
    const V v_end = v + u * dt;
    const M positive = v > 0.0;
    const M keeps_speed =
        (positive & (v_end >= o.singular_speed)) | (~positive & (v_end <= -o.singular_speed));
    irregular |= ~keeps_speed | !(Abs(omega) * dt <= kHoldMaxTurn);
    predicted_plant = true;
    const Lanes2 cl = dl.Designed(chi_l.x, chi_l.y);
    const Lanes2 ct = dth.Designed(chi_t.x, chi_t.y);
    dev_l = {cl.x - next_l.x, cl.y - next_l.y};
    dev_t = {ct.x - next_t.x, ct.y - next_t.y};
  } else {
    // eq. 2.9 held.
    const V F = p.kl1 * e_l_dot - p.kl0 * e_l - D;
    const V G = p.kt1 * e_theta_dot - p.kt0 * e_theta - DD;
    const V f = F * (0.5 * inv_rho2);  // = F * (0.5 / rho2) to the bit
    const V ax = f * rx + G * -ry;
    const V ay = f * ry + G * rx;
    u = ax * c0 + ay * s0;
    omega = (-ax * s0 + ay * c0) / v;
  }

  // B, C, BB, CC of eq. 2.8: the robust term's input map, and reported.
  const bool robust = o.robust.enabled;
  V B{}, C{}, BB{}, CC{};
  if (robust || k.report) {
    B = 2.0 * (rx * c0 + ry * s0);
    C = 2.0 * v * (ry * c0 - rx * s0);
    BB = (rx * s0 - ry * c0) * inv_rho2;
    CC = v * (rx * c0 + ry * s0) * inv_rho2;
  }
  V du_omega = Broadcast(0.0), du_u = Broadcast(0.0);
  if (robust) {
    // ComputeRobustTerm: mu = 2 M^T (P12 E + P22 E'), du = -rho/(1-k) mu / max(|mu|, eps).
    const V w1 = p.pl10 * e_l + p.pl11 * e_l_dot;
    const V w2 = p.pt10 * e_theta + p.pt11 * e_theta_dot;
    const V mu_omega = (2.0 * C) * w1 + (2.0 * CC) * w2;
    const V mu_u = (2.0 * B) * w1 + (2.0 * BB) * w2;
    const V norm = Sqrt(mu_omega * mu_omega + mu_u * mu_u);
    const V denominator = Select(norm <= p.robust_epsilon, p.robust_epsilon, norm);
    du_omega = -p.robust_scale * mu_omega / denominator;
    du_u = -p.robust_scale * mu_u / denominator;
    omega += du_omega;
    u += du_u;
  }

  // ApplyInputLimits.
  M saturated = M{0, 0, 0, 0};
  const InputLimits& lim = o.limits;
  if (!lim.Unlimited()) {
    const V wanted_u = u, wanted_omega = omega;
    V u_hi = Broadcast(lim.u_max), u_lo = Broadcast(-lim.u_max);
    if (std::isfinite(lim.v_max)) {
      const V bound = lim.speed_limit_gain * (lim.v_max - v);
      u_hi = Select(bound < u_hi, bound, u_hi);  // std::min(u_hi, bound)
    }
    if (std::isfinite(lim.v_min)) {
      const V bound = lim.speed_limit_gain * (lim.v_min - v);
      u_lo = Select(u_lo < bound, bound, u_lo);  // std::max(u_lo, bound)
    }
    u = Select(u_lo <= u_hi, Clamp(u, u_lo, u_hi), u_hi);
    omega = Clamp(omega, Broadcast(-lim.omega_max), Broadcast(lim.omega_max));
    saturated = (u != wanted_u) | (omega != wanted_omega);
    // A clipped input does not follow the design: the next step is an entry.
    designed_until =
        Select(saturated, Broadcast(std::numeric_limits<double>::quiet_NaN()), designed_until);
  }

  // The plant: the law's final prediction is the step under its own input, unless the
  // input was clipped or the plant is disturbed.
  V exec_omega = omega, exec_u = u;
  if (c.disturbance) {
    alignas(32) double dw[4], du[4];
    for (int l = 0; l < 4; ++l) {
      const UnicycleInput delta = DisturbanceAt(*c.disturbance, static_cast<int>(i) + l + 1, k.t);
      dw[l] = delta.omega;
      du[l] = delta.u;
    }
    exec_omega += _mm256_load_pd(dw);
    exec_u += _mm256_load_pd(du);
  }
  Rk4Lanes next = predicted;
  if (!predicted_plant || c.disturbance || Bits(saturated) != 0 || robust) {
    next = StepRk4(x, y, theta, v, c0, s0, exec_omega, exec_u, dt);
  }

  per_agent = Bits(irregular);
  if (per_agent == 0xF) return per_agent;
  const M regular = ~irregular;
  auto commit = [&](std::vector<double>& field, V value) {
    Store(field, i, per_agent ? Select(regular, value, Load(field, i)) : value);
  };
  commit(a.x, next.x);
  commit(a.y, next.y);
  commit(a.theta, next.theta);
  commit(a.v, next.v);
  commit(a.branch, e_theta);
  commit(a.has_branch, Broadcast(1.0));
  commit(a.designed_until, designed_until);
  if (k.designing) {
    commit(a.dev_l1, dev_l.x);
    commit(a.dev_l2, dev_l.y);
    commit(a.dev_t1, dev_t.x);
    commit(a.dev_t2, dev_t.y);
  }

  if (k.report) {
    for (int l = 0; l < 4; ++l) {
      const std::size_t agent = i + static_cast<std::size_t>(l);
      if ((per_agent >> l) & 1 || agent >= c.count) continue;
      AgentTickReport& r = reports[agent];
      r.state = {x[l], y[l], theta[l], v[l]};
      ControlOutput& out = r.control;
      out.input = {omega[l], u[l]};
      out.mode = ControlMode::kFeedbackLinearization;
      FormationErrors& e = out.errors;
      e.e_l = e_l[l];
      e.e_l_dot = e_l_dot[l];
      e.e_theta = e_theta[l];
      e.e_theta_dot = e_theta_dot[l];
      e.D = D[l];
      e.B = B[l];
      e.C = C[l];
      e.DD = DD[l];
      e.BB = BB[l];
      e.CC = CC[l];
      e.rho2 = rho2[l];
      e.r = {rx[l], ry[l]};
      out.pos_err = (r.state.Position() - SlotPosition(g, Slot{d[l], alpha[l]})).norm();
      out.saturated = saturated[l] != 0;
      out.robust = {du_omega[l], du_u[l]};
      r.detected =
          c.sensor->has_value() && Detects(r.state.Position(), r.state.theta, g.vl1.p, **c.sensor);
      r.id = static_cast<int>(agent) + 1;
      r.model = AgentModel::k2D;
      r.epoch = c.epoch;
    }
  }
  return per_agent;
}

#pragma GCC pop_options

}  // namespace

AgentBatch2D::AgentBatch2D(const Scenario& scenario, int threads)
    : law_(scenario.controller), disturbance_(scenario.disturbance) {
  if (const std::string why = AgentBatchRefusal(scenario); !why.empty()) {
    throw std::invalid_argument("AgentBatch2D: " + why);
  }
  if (threads < 1) throw std::invalid_argument("AgentBatch2D: threads must be >= 1");
  count_ = scenario.agents.size();
  padded_ = (count_ + 3) / 4 * 4;
  disturbed_ = !disturbance_.Zero();
  if (scenario.surveillance.enabled) sensor_ = scenario.surveillance.sensor;
  vectorized_ = AgentBatchVectorized();
  a_ = std::make_unique<Arrays>(padded_);
  for (std::size_t i = 0; i < padded_; ++i) {
    const UnicycleState& z = scenario.agents[std::min(i, count_ == 0 ? 0 : count_ - 1)];
    a_->x[i] = z.x;
    a_->y[i] = z.y;
    a_->theta[i] = z.theta;
    a_->v[i] = z.v;
  }
  reports_.resize(count_);
  // Contiguous ranges of whole blocks, one per thread.
  const std::size_t blocks = padded_ / 4;
  const auto n_threads = static_cast<std::size_t>(threads);
  for (std::size_t w = 0; w < n_threads; ++w) {
    const std::size_t begin = blocks * w / n_threads * 4;
    const std::size_t end = blocks * (w + 1) / n_threads * 4;
    ranges_.emplace_back(begin, end);
  }
  counts_.resize(n_threads);
  for (std::size_t w = 1; w < n_threads; ++w) workers_.emplace_back([this, w] { Worker(w); });
}

AgentBatch2D::~AgentBatch2D() {
  {
    std::lock_guard<std::mutex> lock(mutex_);
    stopping_ = true;
  }
  wake_.notify_all();
  for (std::thread& t : workers_) t.join();
}

void AgentBatch2D::Track(std::uint32_t epoch, const std::vector<Slot>& slots) {
  if (slots.size() != count_) {
    throw std::invalid_argument("AgentBatch2D::Track: " + std::to_string(slots.size()) +
                                " slots for " + std::to_string(count_) + " agents");
  }
  for (const Slot& s : slots) (void)FormationController2D::Start(s);  // validates
  for (std::size_t i = 0; i < padded_; ++i) {
    const Slot& s = slots[std::min(i, count_ - 1)];
    a_->d[i] = s.d;
    a_->alpha[i] = s.alpha;
    if (tracking_) {
      // FormationController2D::Reslot: the branch restarts, the next step is an entry.
      a_->has_branch[i] = 0.0;
      a_->designed_until[i] = std::numeric_limits<double>::quiet_NaN();
    }
  }
  epoch_ = epoch;
  tracking_ = true;
}

UnicycleState AgentBatch2D::State(std::size_t i) const {
  return {a_->x[i], a_->y[i], a_->theta[i], a_->v[i]};
}

AgentBatch2D::LaneCounts AgentBatch2D::lane_counts() const {
  LaneCounts total;
  for (const LaneCounts& c : counts_) {
    total.vector += c.vector;
    total.per_agent += c.per_agent;
  }
  return total;
}

void AgentBatch2D::Step(const StepLeaders& leaders, double t, double dt, bool report) {
  if (!tracking_) throw std::logic_error("AgentBatch2D::Step: no slots (Track first)");
  Tick tick;
  tick.leaders = &leaders.geometry;
  tick.t = t;
  tick.dt = dt;
  tick.report = report;
  const ControllerOptions& o = law_.options();
  tick.designing = DesignsForHold(o.law, HoldInterval{t, dt});
  const ControllerState::Hold before = shared_;
  tick.memory_before = &before;
  const LeaderGeometry& g = leaders.geometry;
  if (tick.designing && g.valid) {
    // What FormationController2D does with every agent's memory, once for all of them.
    shared_.Remember(g, HoldInterval{t, dt});
    shared_.DesignFor(o.gains, dt);
    const ControllerState::Hold::LeadersAfterHold next = shared_.PredictLeaders(g, dt);
    tick.vl1_next = next.vl1;
    tick.phi_next = next.phi_v;
  }
  if (workers_.empty()) {
    StepRange(tick, ranges_[0].first, ranges_[0].second, counts_[0]);
    return;
  }
  {
    std::lock_guard<std::mutex> lock(mutex_);
    tick_ = &tick;
    pending_ = workers_.size();
    failure_ = nullptr;
    ++generation_;
  }
  wake_.notify_all();
  std::exception_ptr mine;
  try {
    StepRange(tick, ranges_[0].first, ranges_[0].second, counts_[0]);
  } catch (...) {
    mine = std::current_exception();
  }
  std::unique_lock<std::mutex> lock(mutex_);
  done_.wait(lock, [this] { return pending_ == 0; });
  tick_ = nullptr;
  if (mine) std::rethrow_exception(mine);
  if (failure_) std::rethrow_exception(failure_);
}

void AgentBatch2D::Worker(std::size_t index) {
  std::uint64_t seen = 0;
  for (;;) {
    const Tick* tick = nullptr;
    {
      std::unique_lock<std::mutex> lock(mutex_);
      wake_.wait(lock, [&] { return stopping_ || generation_ != seen; });
      if (stopping_) return;
      seen = generation_;
      tick = tick_;
    }
    std::exception_ptr failure;
    try {
      StepRange(*tick, ranges_[index].first, ranges_[index].second, counts_[index]);
    } catch (...) {
      failure = std::current_exception();
    }
    {
      std::lock_guard<std::mutex> lock(mutex_);
      if (failure && !failure_) failure_ = failure;
      if (--pending_ == 0) done_.notify_one();
    }
  }
}

void AgentBatch2D::StepRange(const Tick& tick, std::size_t begin, std::size_t end,
                             LaneCounts& counts) {
  if (!tick.leaders->valid || !vectorized_) {
    for (std::size_t i = begin; i < std::min(end, count_); ++i) StepPerAgent(tick, i);
    counts.per_agent += std::min(end, count_) - std::min(begin, count_);
    return;
  }
  const KernelParams params(law_.options());
  std::optional<ChannelLanes> dl, dth;
  if (tick.designing) {
    dl.emplace(shared_.distance);
    dth.emplace(shared_.angle);
  }
  BlockContext context{&tick,
                       &params,
                       dl ? &*dl : nullptr,
                       dth ? &*dth : nullptr,
                       disturbed_ ? &disturbance_ : nullptr,
                       &sensor_,
                       epoch_,
                       count_};
  AgentTickReport* reports = tick.report ? reports_.data() : nullptr;
  for (std::size_t i = begin; i < end; i += 4) {
    const int per_agent = StepBlock(context, *a_, i, reports);
    const std::size_t lanes = std::min<std::size_t>(4, count_ > i ? count_ - i : 0);
    for (std::size_t l = 0; l < lanes; ++l) {
      if ((per_agent >> l) & 1) {
        StepPerAgent(tick, i + l);
        ++counts.per_agent;
      } else {
        ++counts.vector;
      }
    }
  }
}

void AgentBatch2D::StepPerAgent(const Tick& tick, std::size_t i) {
  // The agent's ControllerState gathered from the arrays; FormationController2D steps it
  // as Dynamics2D::Step does, and the arrays take it back.
  Arrays& a = *a_;
  ControllerState state;
  state.slot = {a.d[i], a.alpha[i]};
  if (a.has_branch[i] != 0.0) state.e_theta_branch = a.branch[i];
  state.polar_active = a.polar[i] != 0.0;
  state.hold = *tick.memory_before;
  state.hold.designed_until = a.designed_until[i];
  state.hold.deviation_distance = {a.dev_l1[i], a.dev_l2[i]};
  state.hold.deviation_angle = {a.dev_t1[i], a.dev_t2[i]};
  const UnicycleState z = State(i);
  const ControlOutput out =
      law_.Compute(state, z, *tick.leaders, HoldInterval{tick.t, tick.dt}, &state);
  a.branch[i] = state.e_theta_branch.value_or(0.0);
  a.has_branch[i] = state.e_theta_branch ? 1.0 : 0.0;
  a.polar[i] = state.polar_active ? 1.0 : 0.0;
  a.designed_until[i] = state.hold.designed_until;
  a.dev_l1[i] = state.hold.deviation_distance.x();
  a.dev_l2[i] = state.hold.deviation_distance.y();
  a.dev_t1[i] = state.hold.deviation_angle.x();
  a.dev_t2[i] = state.hold.deviation_angle.y();
  const int id = static_cast<int>(i) + 1;
  const UnicycleInput executed =
      disturbed_ ? Disturbed(out.input, DisturbanceAt(disturbance_, id, tick.t)) : out.input;
  const UnicycleState next = StepUnicycleRk4(z, executed, tick.dt);
  a.x[i] = next.x;
  a.y[i] = next.y;
  a.theta[i] = next.theta;
  a.v[i] = next.v;
  if (tick.report) {
    AgentTickReport& r = reports_[i];
    r.state = z;
    r.control = out;
    r.detected = sensor_ && Detects(z.Position(), z.theta, tick.leaders->vl1.p, *sensor_);
    r.id = id;
    r.model = AgentModel::k2D;
    r.epoch = epoch_;
  }
}

}  // namespace swarm
