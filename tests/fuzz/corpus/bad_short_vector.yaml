name: x
fluid:
  - box: {min: [0, 0], max: [1]}
time: {end: 1}
