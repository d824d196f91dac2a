# 3D agents, short: 6 agents take the octahedron (circumradius 10 m: four slots around
# VL1, one above, one below) while the virtual structure flies at 2 m/s, climbs at
# 0.5 m/s and turns at 0.1 rad/s; 15 s at dt = 0.01 s. The lockstep process test
# (tests/multiprocess/test_swarm.py Lockstep3DTest) runs it as processes and compares the
# recording with swarm-sim's byte for byte; a reshape to two_ring at t = 8 s is in it.
name: climbing_octahedron_short
model: 3d
dt: 0.01
duration: 15
record_every: 5
tolerance: 1.0e-2
controller:
  gains_3d: {j: [1.2, 1.2, 1.2], k: [1.0, 1.0, 1.0]}
leader:
  position: [0, 0]
  altitude: 2
  path_heading: 0
  speed: 2
  vl2_distance: 10
  climb_rate: {offset: 0.5, amplitude: 0.2, frequency: 0.5}
  frame: {mode: rate, rate: 0.1}
agents:
  - {x: 8, y: 2, z: 0, theta: 0.2, v: 2}
  - {x: 1, y: 9, z: 4, theta: 0.6, phi: 0.1, v: 2}
  - {x: -9, y: 1, z: 1, theta: -0.3, v: 2}
  - {x: 2, y: -11, z: 3, theta: 0.4, phi: -0.1, v: 2}
  - {x: 0, y: 1, z: 10, theta: 0.0, phi: 0.2, v: 2}
  - {x: -1, y: -1, z: -7, theta: 0.1, v: 2}
formation: octahedron
reshapes:
  - {t: 8, formation: two_ring}
