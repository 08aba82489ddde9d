# A standing gravity wave against linear theory (Lamb 1932, section 228): a periodic channel
# 1 m long, water d = 0.25 m deep, started flat with the velocity of the linear standing wave of
# amplitude a = 0.01 m at the instant its surface is flat, u = A sin(kx) cosh(ky),
# v = -A cos(kx) sinh(ky), A = a omega / sinh(kd) = 0.03268 m/s. omega^2 = g k tanh(k d) gives
# the period T = 0.8357 s, and the amplitude stays constant (the viscous decay 2 nu k^2 is
# 8e-5 1/s). The production scheme (no scheme keys), ten periods, vtk output every 0.02 s for
# tools/standing_wave.py, which measures the period, the mode's amplitude per period, the
# water's summation density and the noise by depth; the same wave is
# ProductionScheme.StandingWaveHasTheLinearPeriodAndKeepsItsDensity (make test).
name: standing_wave
domain: {min: [0, -0.04], max: [1.0, 0.4], periodic: [true, false]}
physics: {gravity: [0, -9.81], density: 1000, viscosity: 1.0e-6}
numerics:
  dx: 0.01
  dt_max: 0.004
fluid:
  - box: {min: [0, 0], max: [1.0, 0.25]}
    initial_velocity: {type: standing_wave, amplitude: 0.03268, wavelength: 1.0, bed: 0}
walls:
  - tank: {min: [0, 0], max: [1.0, 0.4], sides: [bottom]}
output: {directory: output/standing_wave, interval: 0.02}
time: {end: 8.4}
