# A world on an imported ESRI grid with two trees and two tasks.
name: small_file
description: imported grid
robot: robots/scout2.yaml
terrain:
  file: small.asc
  format: esri
  resolution: 0.5
  origin: [0, 0]
obstacles:
  - {x: 2.0, y: 2.0, radius: 0.3, height: 4.0}
  - {x: 3.5, y: 1.0}
tasks:
  - {name: default, start: [0.5, 0.5, 0.0], goal: [4.5, 3.5]}
  - {name: back, start: [4.5, 3.5, 3.14], goal: [0.5, 0.5, 0.0]}
