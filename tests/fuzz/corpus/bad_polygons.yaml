name: polygons
domain: {min: [0, 0], max: [1, 1]}
numerics: {dx: 0.02}
time: {end: 0.1}
fluid:
  - polygon: [[0.1, 0.1], [0.5, 0.5], [0.5, 0.1], [0.1, 0.3]]
walls:
  - polygon: [[0.6, 0.6], [0.9, 0.6], [0.75, 0.7], [0.9, 0.9], [0.6, 0.9], [0.75, 0.7]]
porous:
  - {polygon: [[0.6, 0.1], [0.9, 0.1], [0.8, 0.1], [0.8, 0.4]], porosity: 0.4, d50: 0.01}
