# Beyond the paper: the band V_min > v_t > (V_max - V_min)/2 where no constant Theta'
# keeps every slot's speed in [V_min, V_max] (eq. 4.17 leaves it undefined; the planner
# refuses count: plan here). Flown anyway with an explicit count at the largest Theta' that
# keeps every slot under V_max ((V_max - v_t)/d = 0.8 rad/s): a UAV whose slot is slower
# than V_min cannot sit on it (it cannot slow down), runs ahead of it and is turned back by
# its law. Measured (swarm-sim): coverage 0.81 / 0.88 / 0.91 / 0.95 with 2 / 3 / 4 / 6
# UAVs, longest gap 2.2 / 1.4 / 1.0 / 0.6 s, 0.99 first with 12 (0.992), speeds always
# within [7, 13]. The rejoin-at-once estimate says 2 cover fully, which holds only for a
# target on a straight line; this one turns (docs/math.md section 6.7).
# `swarm-coordinator plan-surveillance --scenario config/surveillance_band.yaml` flies
# each candidate count, spacing and Theta' of this file in process and advises from that.
name: surveillance_band
dt: 0.01
duration: 60
record_every: 5
tolerance: 1.0e-2
surveillance:
  target: {position: [0, 0], heading: 0, speed: 5, turn_rate: {amplitude: 0.5, frequency: 0.3}}
  uav: {v_min: 7, v_max: 13}
  sensor: {gamma: pi/2, l_min: 8, l_max: 12}
  radius: 10
  frame_rate: 0.8
  count: 4
  spacing: full
