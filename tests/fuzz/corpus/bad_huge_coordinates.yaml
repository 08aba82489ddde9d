domain: {min: [-1.0e+308, -1.0e+308], max: [1.0e+308, 1.0e+308]}
numerics: {dx: 1.0e+300}
time: {end: 1}
fluid: [{box: {min: [-1.0e+308, -1.0e+308], max: [1.0e+308, 1.0e+308]}}]
porous: [{box: {min: [-1.0e+308, -1.0e+308], max: [1.0e+308, 1.0e+308]}, porosity: 0.5, d50: 0.01}]
