# Application flume of Wu, Rubinato & Gui (2020) §5: a 60 m periodic channel, water depth
# 2.4 m, current ~1 m/s, a square porous block 1.2 m x 1.2 m on the bed at x = 30 m, n = 0.25,
# dx = 0.1 m. Set-up, choices and measured numbers: docs/flumes.md.
#
# From the paper: 60 m long, depth 2.4 m, nu = 1e-6 m^2/s, block lower-left corner (30.0, 0.0),
# blocks 0.6/0.9/1.2/1.5 m at n = 0.5, the 1.2 m block at n = 0.25 and 0.125; Table 1's
# dx = 0.1 m (the text's 0.15 m), convergence at 0.096 / 0.104 m; 100 s simulated; sections at
# x = 25-29, 30.1-30.5 and 31-36 m (its Figs. 11-22).
#
# Not in the paper, chosen here:
#  - inflow: the paper reports upstream velocities of ~1 m/s without stating the inflow; the zone
#    holds a depth-averaged U0 = 1.0 m/s with a rough-bed log-law profile (ks = 0.01 m,
#    z0 = ks/30; u* = 0.053 m/s), the profile a hydraulic engineer expects of a 2.4 m deep
#    current over a flume bed. No slope: in the periodic channel the current is driven by the
#    damping zone and a discharge drive (a body force along x, T = 2 s, set by a PI law: its
#    integral on the inflow, its proportional term on the mean U of all the water, which damps
#    the channel's sloshing; docs/decisions/0005-damping-zone.md, 0008-discharge-drive.md).
#  - d50 = 0.15 m: the paper's "particle size is 0.15" read as the stone size (METHOD.md reads
#    it as the text's dx; either way no other size is given). Wu 2020 eq. 12 (METHOD.md §2):
#    Kp = 3.2e-7 m^2, Cf = 0.066.
#  - damping zone x in [52, 60] m: 8 m (3.3 depths) long and 16 m behind the last section, so
#    that the wake of the largest block (recirculation ~10 block heights) is relaxed before it
#    re-enters; tau = 0.05 s (a particle spends ~8 s, 160 tau, in the zone): a stiff zone holds
#    the inflow's 1 s means near U0 against the seiche between the block and the zone
#    (docs/decisions/0005-damping-zone.md, addendum).
#  - spin_up 25 s (the inflow statistics of summary.json start there): the start-up's last swing
#    ends at ~22 s (docs/decisions/0013-flume-setup.md).
#  - turbulence: Smagorinsky SPS, Cs = 0.12 (METHOD.md §5): Re = U0 D / nu = 2.4e6.
#  - scheme: the production scheme (no scheme keys; docs/decisions/0010-production-scheme.md),
#    its PPE tolerance (the default 1e-5; at 1e-3 the warm-started solve stops at once and leaves the
#    hydrostatic pressure 1e-3 rho g H off, which set still water moving) and Fickian shifting.
#  - the porous zone reaches the 5 wall layers of the bed (no porous/clear interface at the bed).
#    5 layers, not the default 3: the bed must hold the kernel support of the block's
#    particles, 2 h - dx / 2 = 0.47 m with the scaled h below (porosph check refuses fewer).
#  - dt_max 0.02 s (the CFL limit 0.2 h / 1.3 m/s is 0.02 s at dx = 0.1 m).
#  - the block's lattice spacing is dx / sqrt(n); h_scaling: porosity gives its particles
#    h = 1.3 dx / sqrt(n), the same h / spacing as in clear water (docs/porous.md §11), and
#    porosity_reference: kernel compares rho* with the kernel average of n, what particles at
#    n / dx^2 sum to across the 2 dx interface layer (just inside the face 1.44 n rho0 at
#    n = 0.25; against n(x) rho0 the run stopped on the sane band at step 2; docs/porous.md §12).
#    h_over_dx 2.0-2.5 everywhere instead took thousands of PPE iterations a step
#    (docs/decisions/0013-flume-setup.md).
name: flume60_b12_n025
domain: {min: [0, -0.5], max: [60.0, 3.6], periodic: [true, false]}
physics:
  gravity: [0, -9.81]
  slope: 0
  density: 1000
  viscosity: 1.0e-6
  turbulence: {model: smagorinsky, cs: 0.12}
numerics:
  dx: 0.1
  h_over_dx: 1.3
  wall_layers: 5
  h_scaling: porosity
  porosity_reference: kernel
  cfl: 0.2
  dt_max: 0.02
  shifting: {enabled: true, coefficient: 2.0}
fluid:
  - box: {min: [0, 0], max: [60.0, 2.4]}
    initial_velocity: {type: uniform, value: [1.0, 0]}
walls:
  - tank: {min: [0, 0], max: [60.0, 3.6], sides: [bottom]}
porous:
  - box: {min: [30.0, -0.5], max: [31.2, 1.2]}
    porosity: 0.25
    d50: 0.15
flow:
  damping_zone:
    {x_min: 52.0, x_max: 60.0, velocity: 1.0, profile: log_law, depth: 2.4, roughness: 0.01,
     tau: 0.05, spin_up: 25, drive_time: 2.0, drive_proportional: channel}
output:
  directory: output/flume60_b12_n025
  interval: 1.0
  checkpoint_interval: 10
  # U, V, vorticity, p and n on a grid from 6 m before the block to the zone (the 1.2 m block's
  # return flow reached past 40 m, docs/flumes.md) at every output time, and their
  # means over probes.averaging: the fields and back-vortex metrics of tools/post_flume.py
  # (docs/post-processing.md); the same grid at every dx, for the convergence comparison.
  grid: {min: [24.0, 0.05], max: [52.0, 2.35], spacing: 0.1}
probes:
  interval: 0.2
  averaging: {start: 20, end: 100}
  sections:
    # upstream (x = 25-29 m), through the block (30.1-30.5 m), back vortex (31-36 m)
    - {name: x25.00, x: 25.00, y_min: 0.05, y_max: 2.35, count: 47}
    - {name: x26.00, x: 26.00, y_min: 0.05, y_max: 2.35, count: 47}
    - {name: x27.00, x: 27.00, y_min: 0.05, y_max: 2.35, count: 47}
    - {name: x28.00, x: 28.00, y_min: 0.05, y_max: 2.35, count: 47}
    - {name: x29.00, x: 29.00, y_min: 0.05, y_max: 2.35, count: 47}
    - {name: x30.10, x: 30.10, y_min: 0.05, y_max: 2.35, count: 47}
    - {name: x30.20, x: 30.20, y_min: 0.05, y_max: 2.35, count: 47}
    - {name: x30.30, x: 30.30, y_min: 0.05, y_max: 2.35, count: 47}
    - {name: x30.40, x: 30.40, y_min: 0.05, y_max: 2.35, count: 47}
    - {name: x30.50, x: 30.50, y_min: 0.05, y_max: 2.35, count: 47}
    - {name: x31.00, x: 31.00, y_min: 0.05, y_max: 2.35, count: 47}
    - {name: x32.00, x: 32.00, y_min: 0.05, y_max: 2.35, count: 47}
    - {name: x33.00, x: 33.00, y_min: 0.05, y_max: 2.35, count: 47}
    - {name: x34.00, x: 34.00, y_min: 0.05, y_max: 2.35, count: 47}
    - {name: x35.00, x: 35.00, y_min: 0.05, y_max: 2.35, count: 47}
    - {name: x36.00, x: 36.00, y_min: 0.05, y_max: 2.35, count: 47}
time: {end: 100}
