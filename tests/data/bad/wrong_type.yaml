name: wrong_type
terrain:
  generator: plane
  size: [10, 10]
  resolution: fine
tasks:
  - {name: default, start: [1, 1, 0], goal: [8, 8]}
