name: nan_terrain
terrain:
  file: nan_height.asc
tasks:
  - {name: default, start: [0, 0, 0], goal: [1, 1]}
