# config/table1_disturbed.yaml with the Lyapunov-redesign term (eq. 3.6-3.12, math.md
# section 5): rho bounds the disturbance norm (sqrt(0.07^2 + 0.25^2) = 0.26 <= 0.3), the
# epsilon boundary layer keeps the input continuous (no chattering), and the angle weight
# balances the two channels' units (agent/control/robust_redesign.h). Final pos_err ~1e-3 m
# instead of 0.2-0.6 m.
name: table1_robust
dt: 0.001   # control period; the default law is designed for the hold (docs/math.md section 8), law: continuous biases pos_err by O(dt)
duration: 60
record_every: 20
tolerance: 1.0e-3
controller:
  gains:
    distance: {lambda: 0.5, gamma: 0.4}
    angle: {lambda: 0.5, gamma: 0.4}
  robust: {rho: 0.3, k: 0, epsilon: 10, weights: {distance: 1, angle: 10000}}
leader:
  position: [-10, -20]
  path_heading: pi/2
  speed: 1
  frame_angle: 0
  vl2_distance: 10
  path_rate: {amplitude: -0.2, frequency: 0.1}
  frame: {mode: vl2_speed, vl2_speed: 2}
agents:
  - {x: 23, y: -32, theta: 1.2, v: 10}
  - {x: 10, y: -48, theta: -pi, v: 10}
  - {x: -13, y: -56, theta: 1.2, v: 10}
  - {x: 12, y: -56, theta: -0.7, v: 10}
  - {x: 4, y: -37, theta: 0.6, v: 10}
  - {x: 32, y: -48, theta: 2.2, v: 10}
formation: hexagon
disturbance:   # on the executed inputs, bounded: |d_omega| <= 0.07 rad/s, |d_u| <= 0.25 m/s^2
  seed: 7
  omega: {bias: 0.03, amplitude: 0.02, frequency: 0.7, random: 0.02, random_period: 0.5}
  u: {bias: 0.1, amplitude: 0.1, frequency: 0.3, random: 0.05, random_period: 0.5}
