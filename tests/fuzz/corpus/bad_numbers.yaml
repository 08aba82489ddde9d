numerics: {dx: .nan, cfl: -1}
time: {end: 1e999}
