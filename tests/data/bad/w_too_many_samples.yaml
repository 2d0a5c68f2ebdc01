name: w
terrain: {generator: plane, size: [1000, 1000], resolution: 0.00001}
tasks:
  - {name: default, start: [1, 1, 0], goal: [5, 5]}
