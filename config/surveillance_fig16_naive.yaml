# Fig. 16 with the naive count ceil(2 pi/gamma) = 4 instead of N* = 6: with the frame
# turning at -0.3 rad/s the UAVs sensors leave gaps (coverage clearly below 1).
name: surveillance_fig16_naive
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
  count: 4        # the naive ceil(2 pi / gamma)
  spacing: full
