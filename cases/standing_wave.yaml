# A standing gravity wave against linear theory (Lamb 1932, section 228): a periodic channel
# 1 m long, water 0.25 m deep, its surface at t = 0 at 0.25 + 0.01 cos(2 pi x), at rest.
# omega^2 = g k tanh(k d) gives the period T = 0.8357 s, and the amplitude stays constant (the
# viscous decay 2 nu k^2 is 8e-5 1/s). The case of tests/validation/test_standing_wave.cpp, with
# vtk output every 0.02 s for tools/standing_wave.py, which measures the period, the mode's
# amplitude per period, the water's summation density (it must stay rho0) and the noise (the
# velocity less the linear mode) by depth. About a minute on one core.
#
# The scheme is the flumes' default (symmetric gradient, divergence source, shifting). The
# hydrostatic split on the water's local level with its surface layer (docs/decisions/
# 0007-hydrostatic-split.md) is the line commented out under ppe; docs/flumes.md "The water
# expands" compares the two.
name: standing_wave
domain: {min: [0, -0.04], max: [1.0, 0.4], periodic: [true, false]}
physics: {gravity: [0, -9.81], density: 1000, viscosity: 1.0e-6}
numerics:
  dx: 0.01
  dt_max: 0.004
  pressure_gradient: symmetric
  ppe: {operator: consistent, source: divergence, solver: amg_pcg, tolerance: 1.0e-5}
  # ppe: {operator: consistent, source: divergence, solver: amg_pcg, tolerance: 1.0e-5,
  #       hydrostatic_split: true, split_level: local, split_layer: 6}
  shifting: {enabled: true, coefficient: 2.0}
fluid:
  - polygon:
    [[0, 0], [1, 0], [1.000000, 0.260000], [0.980000, 0.259921], [0.960000, 0.259686],
     [0.940000, 0.259298], [0.920000, 0.258763], [0.900000, 0.258090], [0.880000, 0.257290],
     [0.860000, 0.256374], [0.840000, 0.255358], [0.820000, 0.254258], [0.800000, 0.253090],
     [0.780000, 0.251874], [0.760000, 0.250628], [0.740000, 0.249372], [0.720000, 0.248126],
     [0.700000, 0.246910], [0.680000, 0.245742], [0.660000, 0.244642], [0.640000, 0.243626],
     [0.620000, 0.242710], [0.600000, 0.241910], [0.580000, 0.241237], [0.560000, 0.240702],
     [0.540000, 0.240314], [0.520000, 0.240079], [0.500000, 0.240000], [0.480000, 0.240079],
     [0.460000, 0.240314], [0.440000, 0.240702], [0.420000, 0.241237], [0.400000, 0.241910],
     [0.380000, 0.242710], [0.360000, 0.243626], [0.340000, 0.244642], [0.320000, 0.245742],
     [0.300000, 0.246910], [0.280000, 0.248126], [0.260000, 0.249372], [0.240000, 0.250628],
     [0.220000, 0.251874], [0.200000, 0.253090], [0.180000, 0.254258], [0.160000, 0.255358],
     [0.140000, 0.256374], [0.120000, 0.257290], [0.100000, 0.258090], [0.080000, 0.258763],
     [0.060000, 0.259298], [0.040000, 0.259686], [0.020000, 0.259921], [0.000000, 0.260000]]
walls:
  - tank: {min: [0, 0], max: [1.0, 0.4], sides: [bottom]}
output: {directory: output/standing_wave, interval: 0.02}
time: {end: 3.0}
