name: w
terrain: {generator: plane, size: [05, 10], resolution: 0.1}
tasks:
  # {name: default, start: [1], goal: [5, 5]}
