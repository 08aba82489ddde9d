name: collide
domain: {min: [-0.1, -0.1], max: [0.3, 0.2]}
physics: {gravity: [0, 0], density: 1000, viscosity: 1.0e-6}
numerics: {dx: 0.01, cfl: 1.0}
fluid:
  - box: {min: [0, 0], max: [0.05, 0.05]}
    initial_velocity: {type: uniform, value: [100, 0]}
  - box: {min: [0.05, 0], max: [0.1, 0.05]}
    initial_velocity: {type: uniform, value: [-100, 0]}
output: {directory: out, interval: 0.01}
time: {end: 0.01}
