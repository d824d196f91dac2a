# Woo 2008, Fig. 16: UAVs with V in [7, 13] m/s and a pi/2 sensor (range 8..12 m) keep a
# ground target (v_t = 10 m/s, omega_t = 2 sin(2t/3)) under surveillance on a 10 m circle
# turning at Theta' = -0.3 rad/s. count: plan takes the planner's N* = 6 (eq. 4.13, case I);
# config/surveillance_fig16_naive.yaml flies the naive ceil(2 pi/gamma) = 4 and leaves gaps.
name: surveillance_fig16
dt: 0.01
duration: 60
record_every: 5
tolerance: 1.0e-2
surveillance:
  target: {position: [0, 0], heading: 0, speed: 10, turn_rate: {amplitude: 2, frequency: 0.66666666666666667}}
  uav: {v_min: 7, v_max: 13}
  sensor: {gamma: pi/2, l_min: 8, l_max: 12}
  radius: 10
  frame_rate: -0.3
  count: plan
