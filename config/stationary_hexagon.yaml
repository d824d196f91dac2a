# A stationary formation (chapter III A): the virtual structure at rest, six agents
# starting at rest (v = 0, where the feedback-linearizing law is singular) gather into
# the hexagon under the polar standstill controller and hold it.
name: stationary_hexagon
dt: 0.01
duration: 120
record_every: 10
tolerance: 0.05
controller:
  standstill: {enabled: true, enter_speed: 0.02, exit_speed: 0.1,
               gains: {M: 1.0, k1: 0.5, k2: 1.0, kv: 2.0}}
leader:
  position: [0, 0]
  path_heading: 0
  speed: 0
  vl2_distance: 10
  frame: {mode: rate, rate: 0}
agents:
  - {x: -20, y: 25, theta: -2.0, v: 0}
  - {x: -12, y: 16, theta: -1.3, v: 0}
  - {x: -4, y: 7, theta: -0.6, v: 0}
  - {x: 4, y: -2, theta: 0.1, v: 0}
  - {x: 12, y: -11, theta: 0.8, v: 0}
  - {x: 20, y: -20, theta: 1.5, v: 0}
formation: hexagon
