# Woo 2008, chapter II: six agents build the Table II hexagon from Table I (Fig. 5/6).
# Initial conditions as reconstructed in docs/math.md section 7. VL1 is a unicycle with
# u = 0, omega = -0.2 sin(t/10); VL2 keeps speed 2 at d_v = 10 (eq. 2.17).
name: table1_hexagon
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
