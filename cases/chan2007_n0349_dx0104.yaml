# Verification flume of Wu, Rubinato & Gui (2020) §4, after Chan, Leu & Lai (2007, J. Hydraul.
# Res. 45:216-226): a current at U0 = 0.13 m/s over a porous block on the bed, porosity 0.349.
# Set-up, choices and measured numbers: docs/flumes.md.
# CONVERGENCE VARIANT of chan2007_n0349.yaml at dx = 0.0104 m (the paper's Fig. 8): the lattice fills
# the 0.22 m deep box with 21 rows (0.218 m of water), and the period is 577 dx = 6.0008 m (a
# periodic lattice must tile the period: 6 m / 0.0104 m = 576.9); everything else as chan2007_n0349.
#
# From the paper: channel 6.0 m long, periodic in x with a damping zone at the outlet/inlet
# junction; inflow 0.13 m/s; block 0.15 m long, H = 0.075 m high, upstream face 2.915 m from the
# inlet; nu = 1e-6 m^2/s; n = 0.349; dx = 0.01 m; 100 s simulated; profiles at X/H = -1.4, 0.33,
# 1.67, 4.47 (X from the upstream face) averaged after a >= 20 s spin-up.
#
# Not in the paper, chosen here:
#  - water depth D = 0.22 m: Table 1 lists 15,000 particles at dx = 0.01 m over 6 m; 600 columns
#    x (22 fluid rows + 3 bed wall layers) = 15,000 exactly (the block's sparser lattice takes
#    off ~60). The domain top (0.40 m) leaves room for the surface to move.
#  - d50 = 0.01 m, the reference size d0 of the paper's eq. 12 (METHOD.md §2), where the closure
#    reduces to Kp = 1.643e-7 n^3 / (1 - n)^2: Kp = 1.65e-8 m^2, Cf = 0.32 at n = 0.349. Chan et
#    al.'s material is not described in the paper.
#  - slope: the paper's 0.005 is NOT applied (physics.slope 0). In a periodic channel the
#    tilted-gravity component g S = 0.049 m/s^2 has nothing to balance it except the bed friction
#    (~1e-4 m/s^2 of a 0.13 m/s, 0.22 m deep current) and the zone: the current would gain
#    ~2 m/s per 46 s pass. In the experiment the slope is balanced by the flume's tailwater. The
#    damping zone shapes the inflow and a discharge drive holds it: a body force along x set
#    by a PI law, T = 2 s, its integral on the inflow and its proportional term on the mean U
#    of all the water (docs/decisions/0005-damping-zone.md, 0008-discharge-drive.md).
#  - damping zone x in [5.5, 6.0] m (2.3 depths long, 2.4 block lengths behind the X/H = 4.47
#    section), uniform target U0 (the paper gives one inflow speed, its Fig. 3 a near-uniform
#    exit profile), tau = 0.05 s (a particle spends ~3.8 s, 76 tau, in the zone): against 0.2 s
#    it halves the RMS deviation of the inflow's 1 s means from U0 and leaves the profiles at the
#    four sections unchanged (docs/decisions/0005-damping-zone.md, addendum).
#  - turbulence: Smagorinsky SPS, Cs = 0.12 (METHOD.md §5): Re = U0 D / nu ~ 29,000.
#  - scheme: the production scheme (no scheme keys; docs/decisions/0010-production-scheme.md),
#    its PPE tolerance (the default 1e-5; at 1e-3 the warm-started solve stops at once and leaves the
#    hydrostatic pressure 1e-3 rho g H off, which set still water moving) and Fickian shifting.
#  - the porous zone reaches 3 layers into the bed so that the bed under the block is no
#    porous/clear interface (as cases/porous_dambreak_liu1999.yaml).
name: chan2007_n0349_dx0104
domain: {min: [0, -0.0312], max: [6.0008, 0.40], periodic: [true, false]}
physics:
  gravity: [0, -9.81]
  slope: 0
  density: 1000
  viscosity: 1.0e-6
  turbulence: {model: smagorinsky, cs: 0.12}
numerics:
  dx: 0.0104
  cfl: 0.2
  dt_max: 0.005
  shifting: {enabled: true, coefficient: 2.0}
fluid:
  - box: {min: [0, 0], max: [6.0008, 0.22]}
    initial_velocity: {type: uniform, value: [0.13, 0]}
walls:
  - tank: {min: [0, 0], max: [6.0008, 0.40], sides: [bottom]}
porous:
  - box: {min: [2.915, -0.0312], max: [3.065, 0.075]}
    porosity: 0.349
    d50: 0.01
flow:
  damping_zone:
    {x_min: 5.5, x_max: 6.0008, velocity: 0.13, profile: uniform, tau: 0.05, spin_up: 20,
     drive_time: 2.0, drive_proportional: channel}
output:
  directory: output/chan2007_n0349_dx0104
  interval: 1.0
  checkpoint_interval: 10
  # U, V, vorticity, p and n on a grid from 5.5 H before the block to the damping zone (33 H
  # behind it) at every output time, and their means over probes.averaging: the fields and
  # back-vortex metrics of tools/post_flume.py (docs/post-processing.md); the same grid at every
  # dx, for the convergence comparison (a run of a shorter grid: post_flume.py --regrid).
  grid: {min: [2.5, 0.005], max: [5.5, 0.215], spacing: 0.01}
probes:
  interval: 0.1
  averaging: {start: 20, end: 100}
  sections:
    # X/H sections of the paper's Figs. 6-8 (X from the upstream face, H = 0.075 m)
    - {name: xh-1.40, x: 2.810, y_min: 0.005, y_max: 0.215, count: 43}
    - {name: xh0.33, x: 2.93975, y_min: 0.005, y_max: 0.215, count: 43}
    - {name: xh1.67, x: 3.04025, y_min: 0.005, y_max: 0.215, count: 43}
    - {name: xh4.47, x: 3.25025, y_min: 0.005, y_max: 0.215, count: 43}
    # inlet (just past the periodic seam) and outlet (just before the zone), as the paper's Fig. 3
    - {name: x0.05, x: 0.05, y_min: 0.005, y_max: 0.215, count: 43}
    - {name: x5.45, x: 5.45, y_min: 0.005, y_max: 0.215, count: 43}
time: {end: 100}
