# Fig. 17 with the circle spinning the wrong way (Theta' = -1 rad/s): the speeds are the
# same, but the left-looking sensors point away from the target, and coverage collapses
# (the text: Theta' must be positive in case II).
name: surveillance_fig17_reversed
dt: 0.01
duration: 60
record_every: 5
tolerance: 1.0e-2
surveillance:
  target: {position: [0, 0], heading: 0, speed: 2.5, turn_rate: {amplitude: 2, frequency: 0.5}}
  uav: {v_min: 7, v_max: 13}
  sensor: {gamma: 0.4, l_min: 8, l_max: 12}
  radius: 10
  frame_rate: -1   # Theta' < 0: the sensors look away from the target
  alpha_1: pi/4
  count: 3
  spacing: half
