name: thin
domain: {min: [0, 0], max: [1000, 1000]}
numerics: {dx: 0.005}
time: {end: 1}
fluid: [{polygon: [[0, 0], [1000, 999.99], [1000, 1000]]}]
