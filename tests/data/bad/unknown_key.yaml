name: unknown_key
terrain:
  file: ../small.asc
  colour: green
tasks:
  - {name: default, start: [1, 1, 0], goal: [4, 3]}
