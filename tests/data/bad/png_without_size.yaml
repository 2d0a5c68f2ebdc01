name: png_without_size
terrain:
  file: truncated.png
  z_range: [0, 1]
tasks:
  - {name: default, start: [0, 0, 0], goal: [1, 1]}
