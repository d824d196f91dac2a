# Woo 2008, Fig. 17: a slow target (v_t = 2.5 m/s, omega_t = 2 sin(t/2)) and a narrow
# sensor (gamma = 0.4 rad): case II, the circle spins at Theta' = +1 rad/s (w = 10 m/s) and
# N_II* = ceil(2.99889) = 3 UAVs on a half circle (spacing pi/3, alpha_1 = pi/4) cover it.
# config/surveillance_fig17_reversed.yaml spins the other way and coverage collapses.
name: surveillance_fig17
dt: 0.01
duration: 60
record_every: 5
tolerance: 1.0e-2
surveillance:
  target: {position: [0, 0], heading: 0, speed: 2.5, turn_rate: {amplitude: 2, frequency: 0.5}}
  uav: {v_min: 7, v_max: 13}
  sensor: {gamma: 0.4, l_min: 8, l_max: 12}
  radius: 10
  frame_rate: 1
  alpha_1: pi/4
  count: plan
