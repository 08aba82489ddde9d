domain: {min: [0, 0], max: [1, 1]}
numerics: {dx: 0.01}
time: {end: 1}
fluid: [{box: {min: [0, 0], max: [0.5, 0.5]}}]
probes: {interval: 1.0e-9, sections: [{name: s, x: 0.5, y_min: 0.1, y_max: 0.9, count: 100000}]}
