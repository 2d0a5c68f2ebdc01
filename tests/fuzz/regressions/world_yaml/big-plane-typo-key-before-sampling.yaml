name: w
terrain: {generator: plane, size: [2000, 1000], resoluti.n :0o00001}
tasks:
  - {name: default, start: [1, 1, 0], goal: [5, 5]}
