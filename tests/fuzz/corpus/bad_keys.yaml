output: {intervl: 0.1}
numerics: {kernel: 4}
time: {end: 1}
porous: [{porosity: 2}]
