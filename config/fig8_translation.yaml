# Woo 2008, Fig. 8: six agents in the Table IV triangle translate along a curved path
# without rotating (Omega = 0): the frame angle Theta_B stays 0 while the path heading
# swings (decoupled form of docs/math.md section 2).
name: fig8_translation
dt: 0.001
duration: 60
record_every: 20
tolerance: 1.0e-3
leader:
  position: [0, 0]
  path_heading: 0
  speed: 2
  frame_angle: 0
  vl2_distance: 10
  path_rate: {amplitude: 0.15, frequency: 0.15}
  frame: {mode: rate, rate: 0}
agents:
  - {x: 12, y: 3, theta: 0.2, v: 2}
  - {x: 5, y: 8, theta: 0.0, v: 2}
  - {x: -9, y: 11, theta: -0.3, v: 2}
  - {x: -6, y: -2, theta: 0.4, v: 2}
  - {x: -8, y: -14, theta: 0.1, v: 2}
  - {x: 3, y: -5, theta: -0.2, v: 2}
formation: triangle
