# Dam break after Koshizuka & Oka (1996) / Martin & Moyce (1952): a water column a = 0.146 m
# wide and 2a high collapses in a tank 4a long. Low resolution (dx = a/20): the default case of
# `make run`, about 2.5 s on 2 cores. The tank walls and the domain reach 0.72 m and
# 0.75 m so that the run-up jet on the right wall stays inside (it climbs to about 0.62 m by
# t = 0.4 s).
name: dambreak
domain: {min: [-0.03, -0.03], max: [0.614, 0.75]}
physics: {gravity: [0, -9.81], density: 1000, viscosity: 1.0e-6}
numerics:
  dx: 0.0073
  h_over_dx: 1.3
  cfl: 0.2
  dt_max: 1.0e-3
fluid:
  - box: {min: [0, 0], max: [0.146, 0.292]}
walls:
  - tank: {min: [0, 0], max: [0.584, 0.72], sides: [left, right, bottom]}
output: {directory: output/dambreak, interval: 0.01}
time: {end: 0.4}
