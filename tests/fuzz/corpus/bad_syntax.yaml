name: [unclosed
  time: {end:
