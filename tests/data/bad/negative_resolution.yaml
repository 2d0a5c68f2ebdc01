name: negative_resolution
terrain:
  file: ../small.asc
  resolution: -0.1
tasks:
  - {name: default, start: [1, 1, 0], goal: [4, 3]}
