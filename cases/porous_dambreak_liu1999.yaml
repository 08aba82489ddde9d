# Dam break through a porous crushed-rock dam: Liu, Lin, Chang & Sakakiyama (1999) / Lin (1998),
# set-up as in ../shared/validation/porous_dambreak_liu1999/README.md (the olaFlow CR35 case):
# tank 0.89 m long, reservoir x < 0.29 m 0.35 m deep, 0.025 m of water downstream, porous dam
# 0.30 <= x <= 0.59 m over the full height, d50 = 0.0159 m, n = 0.49 (Kp, Cf from the wu2020
# closure, METHOD.md §2). Measured free surfaces at t = 0.35, 0.75, 1.15, 1.55, 1.95 s.
# Coarse (dx = 5 mm, 4,534 fluid particles). NOT yet "a few minutes": measured 2026 on 2 cores,
# 30 steps in 97 s (dt 1e-3 s, ~1,600 PPE iterations a step with the renormalised gradient),
# i.e. ~1 h 50 min for the 2 s; not yet compared with the measurements (tools/validate.py has no
# entry). The renormalised gradient is used: the symmetric one is unstable where walls meet a
# porous zone (docs/porous.md §8).
# The zone reaches into the bed so that the bed is no porous/clear interface.
name: porous_dambreak_liu1999
domain: {min: [-0.03, -0.03], max: [0.92, 0.62]}
physics: {gravity: [0, -9.81], density: 1000, viscosity: 1.0e-6}
numerics:
  dx: 0.005
  cfl: 0.2
  dt_max: 1.0e-3
  pressure_gradient: corrected
fluid:
  - box: {min: [0, 0], max: [0.29, 0.35]}
  - box: {min: [0.29, 0], max: [0.89, 0.025]}
walls:
  - tank: {min: [0, 0], max: [0.89, 0.58], sides: [left, right, bottom]}
porous:
  - box: {min: [0.30, -0.03], max: [0.59, 0.62]}
    porosity: 0.49
    d50: 0.0159
output: {directory: output/porous_dambreak_liu1999, interval: 0.05}
time: {end: 2.0}
