name: w
tasks:
  - {name: default, start: [1, 1, 0], goal: [5, 5]}
