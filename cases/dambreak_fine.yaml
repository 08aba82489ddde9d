# Dam break after Koshizuka & Oka (1996) / Martin & Moyce (1952): a water column a = 0.146 m
# wide and 2a high collapses in a tank 4a long. Same geometry as cases/dambreak.yaml at twice the
# resolution (dx = a/40, 3200 fluid particles): the `dambreak_fine` case of `make validate`
# (tools/validate.py), whose surge front is compared with Koshizuka & Oka up to T* = 3 (t = 0.26 s).
name: dambreak_fine
domain: {min: [-0.03, -0.03], max: [0.614, 0.75]}
physics: {gravity: [0, -9.81], density: 1000, viscosity: 1.0e-6}
numerics:
  dx: 0.00365
  h_over_dx: 1.3
  cfl: 0.2
  dt_max: 1.0e-3
fluid:
  - box: {min: [0, 0], max: [0.146, 0.292]}
walls:
  - tank: {min: [0, 0], max: [0.584, 0.72], sides: [left, right, bottom]}
output: {directory: output/dambreak_fine, interval: 0.01}
time: {end: 0.3}
