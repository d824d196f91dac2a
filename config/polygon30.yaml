# 30 agents scattered around the virtual leaders build a regular 30-gon of radius 20 m
# while the formation drives north at 1 m/s and turns slowly. Made for the distributed
# realtime run (30 agent processes at 20 Hz); -n changes the count.
name: polygon30
dt: 0.01   # lockstep and swarm-sim; a realtime run uses 1/--rate
duration: 40
record_every: 10
tolerance: 0.05
controller:
  gains:
    distance: {lambda: 0.8, gamma: 0.7}
    angle: {lambda: 0.8, gamma: 0.7}
leader:
  position: [0, 0]
  path_heading: pi/2
  speed: 1
  frame_angle: 0
  vl2_distance: 10
  path_rate: 0.02
  frame: {mode: rate, rate: 0.02}
agents:
  generate: {count: 30, center: [0, 0], radius: 40, speed: 1.5, seed: 3}
formation: {shape: polygon, radius: 20}
