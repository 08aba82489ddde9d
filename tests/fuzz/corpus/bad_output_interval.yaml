name: tank
domain: {min: [-0.05, -0.05], max: [0.15, 0.15]}
physics: {gravity: [0, -9.81], density: 1000, viscosity: 1.0e-6}
numerics: {dx: 0.01}
fluid:
  - box: {min: [0, 0], max: [0.1, 0.05]}
walls:
  - tank: {min: [0, 0], max: [0.1, 0.1], sides: [left, right, bottom]}
output: {directory: out, interval: 1.0e-9, checkpoint_interval: 0.015}
time: {end: 0.04}
