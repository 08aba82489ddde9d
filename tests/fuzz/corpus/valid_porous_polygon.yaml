name: porous
domain: {min: [-0.1, -0.1], max: [1.0, 0.6], periodic: [false, false]}
physics: {gravity: [0, -9.81], density: 1000, viscosity: 1.0e-6, slope: 0.01}
numerics:
  dx: 0.02
  kernel: wendland_c2
  scheme: wu2020
  ppe: {solver: cg_jacobi}
  shifting: {enabled: true}
fluid:
  - polygon: [[0, 0], [0.3, 0], [0.3, 0.3], [0, 0.2]]
    initial_velocity: {type: uniform, value: [0.1, 0]}
walls:
  - tank: {min: [0, 0], max: [0.8, 0.5], sides: [left, right, bottom]}
porous:
  - box: {min: [0.4, 0], max: [0.6, 0.2]}
    porosity: 0.4
    closure: engelund
    d50: 0.01
output: {directory: "out dir", interval: 0.05, vtk: false, checkpoint_interval: 0.1}
time: {end: 0.5}
