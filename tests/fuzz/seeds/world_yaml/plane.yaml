name: plane
terrain: {generator: plane, size: [10, 8], resolution: 0.25}
tasks:
  - {name: default, start: [1, 1, 0], goal: [9, 7]}
