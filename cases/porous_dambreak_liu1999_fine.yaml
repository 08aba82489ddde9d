# Dam break through a porous crushed-rock dam: Liu, Lin, Chang & Sakakiyama (1999) / Lin (1998),
# set-up as in ../shared/validation/porous_dambreak_liu1999/README.md (the olaFlow CR35 case):
# tank 0.89 m long, reservoir x < 0.29 m 0.35 m deep, 0.025 m of water downstream, porous dam
# 0.30 <= x <= 0.59 m over the full height, d50 = 0.0159 m, n = 0.49. Measured free surfaces at
# t = 0.35, 0.75, 1.15, 1.55, 1.95 s; compare with `make validate` (tools/validate.py,
# porous_dambreak_liu1999).
#
# Resistance: the van Gent / Engelund closure with the coefficients of the olaFlow CR35 case
# (alpha = 50, beta = 2.0, a calibration of that model, not a measurement; the KC factor is 1
# for a flow that does not oscillate), i.e. nu/Kp = 0.44 1/s and Cf/sqrt(Kp) = 545 1/m. The
# paper's eq. 12 (closure wu2020) gives 6.5 1/s and 1687 1/m for this rock, three times the
# quadratic resistance, and a dam that drains too slowly: cases/porous_dambreak_liu1999_wu2020.yaml
# and docs/decisions/0009-liu-dam-break-closure.md.
#
# FINE: dx = 2.5 mm, 18,047 fluid particles (the coarse case, cases/porous_dambreak_liu1999.yaml,
# has dx = 5 mm), about 7 minutes on one core. Numerics: the production scheme (no scheme keys;
# docs/decisions/0010-production-scheme.md), dt_max 1e-3 s. The zone reaches into the bed so
# that the bed is no porous/clear interface.
name: porous_dambreak_liu1999_fine
domain: {min: [-0.03, -0.03], max: [0.92, 0.62]}
physics: {gravity: [0, -9.81], density: 1000, viscosity: 1.0e-6}
numerics:
  dx: 0.0025
  cfl: 0.2
  dt_max: 1.0e-3
  shifting: {enabled: true}
fluid:
  - box: {min: [0, 0], max: [0.29, 0.35]}
  - box: {min: [0.29, 0], max: [0.89, 0.025]}
walls:
  - tank: {min: [0, 0], max: [0.89, 0.58], sides: [left, right, bottom]}
porous:
  - box: {min: [0.30, -0.03], max: [0.59, 0.62]}
    porosity: 0.49
    d50: 0.0159
    closure: engelund
    alpha: 50
    beta: 2.0
output: {directory: output/porous_dambreak_liu1999_fine, interval: 0.05}
time: {end: 2.0}
