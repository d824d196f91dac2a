# The Table I hexagon run (config/table1_hexagon.yaml) with bounded disturbances on both
# inputs (constant bias + sinusoid + seeded random, eq. 3.6's delta). The nominal law of
# eq. (2.9) leaves a steady error of 0.2-0.6 m; config/table1_robust.yaml adds the
# Lyapunov-redesign term and removes it.
name: table1_disturbed
dt: 0.001   # control period; the default law is designed for the hold (docs/math.md section 8), law: continuous biases pos_err by O(dt)
duration: 60
record_every: 20
tolerance: 1.0e-3
controller:
  gains:
    distance: {lambda: 0.5, gamma: 0.4}
    angle: {lambda: 0.5, gamma: 0.4}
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
