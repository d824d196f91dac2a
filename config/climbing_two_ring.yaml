# 3D agents (docs/math.md section 3, z up): 8 agents build a two-ring formation (rings of
# radius 10 m at +-5 m around VL1, the upper ring rotated by half a spacing) while the
# virtual structure flies at 2 m/s, climbs at 0.5 m/s and turns at Omega = 0.1 rad/s. The
# agents start off their slots at various altitudes, headings and climb angles.
name: climbing_two_ring
model: 3d
dt: 0.001
duration: 60
record_every: 20
tolerance: 1.0e-3
controller:
  gains_3d: {j: [0.8, 0.8, 0.8], k: [0.6, 0.6, 0.6]}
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
