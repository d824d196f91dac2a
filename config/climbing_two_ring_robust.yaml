# The 3D two-ring climb (config/climbing_two_ring.yaml) with bounded disturbances on all
# three inputs of the 3D plant (constant bias + sinusoid + seeded random, eq. 3.6's delta on
# [omega, tau, u]). The nominal law of eq. (2.16) leaves a steady error of tens of cm;
# config/climbing_two_ring_robust.yaml adds the Lyapunov-redesign term (docs/math.md
# section 5.3) and ends inside its derived bound.
name: climbing_two_ring_robust
model: 3d
dt: 0.01
duration: 60
record_every: 5
tolerance: 1.0e-2
controller:
  law: continuous   # eq. 2.16 held, as docs/math.md section 5.3 derives the bound for (the default, hold, is section 8.7)
  gains_3d: {j: [0.8, 0.8, 0.8], k: [0.6, 0.6, 0.6]}
  robust: {rho: 0.3, k: 0, epsilon: 0.1}
leader:
  position: [0, 0]
  altitude: 0
  path_heading: 0
  speed: 2
  frame_angle: 0
  vl2_distance: 10
  climb_rate: 0.5
  frame: {mode: rate, rate: 0.1}
agents:
  - {x: 6, y: -4, z: -8, theta: 0.3, phi: 0.1, v: 2}
  - {x: 3, y: 9, z: -2, theta: 1.2, phi: 0.0, v: 2}
  - {x: -7, y: 5, z: -6, theta: -0.4, phi: 0.2, v: 1.5}
  - {x: -4, y: -8, z: 1, theta: 0.8, phi: -0.1, v: 2}
  - {x: 12, y: 4, z: 7, theta: 0.0, phi: 0.0, v: 2.5}
  - {x: -2, y: 12, z: 3, theta: -1.0, phi: 0.3, v: 2}
  - {x: -11, y: -3, z: 9, theta: 0.5, phi: -0.2, v: 1}
  - {x: 5, y: -12, z: 2, theta: 2.0, phi: 0.1, v: 2}
formation: two_ring
disturbance:   # on the executed inputs: |d_omega| <= 0.07 rad/s, |d_tau| <= 0.07 rad/s, |d_u| <= 0.25 m/s^2
  seed: 11
  omega: {bias: 0.03, amplitude: 0.02, frequency: 0.7, random: 0.02, random_period: 0.5}
  tau: {bias: -0.03, amplitude: 0.02, frequency: 0.5, phase: 1, random: 0.02, random_period: 0.5}
  u: {bias: 0.1, amplitude: 0.1, frequency: 0.3, random: 0.05, random_period: 0.5}
