name: huge_plane_typo
# 2000 x 1000 m at 0.1 m is 2e8 samples (about 28 s and GBs to generate): the misspelt
# key must be reported before any sampling.
terrain: {generator: plane, size: [2000, 1000], resolutoin: 0.1}
tasks:
  - {name: default, start: [1, 1, 0], goal: [5, 5]}
