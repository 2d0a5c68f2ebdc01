name: w
robot: ../../../worlds/robots/scout2.yaml
terrain: {generator: plane, size: [10, 10], resolution: 0.1}
obstacles:
  - {x: 1, y: 1, radius: 0.5}
tasks:
  - {name: default, start: [1.2, 1, 0], goal: [5, 5]}
