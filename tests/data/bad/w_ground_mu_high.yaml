name: w
robot: ../../../worlds/robots/scout2.yaml
ground: {mu_longitudinal: 5, mu_lateral: 0.6}
terrain: {generator: plane, size: [10, 10], resolution: 0.1}
tasks:
  - {name: default, start: [1, 1, 0], goal: [5, 5]}
