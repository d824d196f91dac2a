# Woo 2008, chapter III D: Table III initial conditions, hexagon for 0-20 s, the Table IV
# line for 20-50 s, the Table IV triangle afterwards (Fig. 10/11). Leaders as in
# chapter II (docs/math.md section 7).
name: table3_transformation
dt: 0.001   # control period; the default law is designed for the hold (docs/math.md section 8), law: continuous biases pos_err by O(dt)
duration: 80
record_every: 20
tolerance: 1.0e-3
# The paper gives no gains for this run. With chapter II's (lambda 0.5, gamma 0.4) the
# slowest pole is -0.4 and the 24 m jump of agents 3 and 6 at the line reshape needs
# about 29 s to come within 1e-3 m; poles at -0.6 and -0.7 bring every agent within
# 1e-3 m in about 21 s after each reshape.
controller:
  gains:
    distance: {lambda: 0.7, gamma: 0.6}
    angle: {lambda: 0.7, gamma: 0.6}
leader:
  position: [-10, -20]
  path_heading: pi/2
  speed: 1
  frame_angle: 0
  vl2_distance: 10
  path_rate: {amplitude: -0.2, frequency: 0.1}
  frame: {mode: vl2_speed, vl2_speed: 2}
agents:
  - {x: 11, y: -32, theta: 0.2, v: 1}
  - {x: 10, y: -48, theta: -pi, v: 2}
  - {x: -13, y: -56, theta: 1.2, v: 3}
  - {x: 12, y: -56, theta: -0.7, v: 4}
  - {x: 4, y: -37, theta: -pi/2, v: 5}
  - {x: 32, y: -48, theta: 2.2, v: 6}
formation: hexagon
reshapes:
  - {t: 20, formation: line}
  - {t: 50, formation: triangle}
