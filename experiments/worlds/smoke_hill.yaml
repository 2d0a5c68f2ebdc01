# A small analytic world for the smoke experiment (the CI regression gate): a
# Gaussian hill of 0.8 m beside a 6 m straight task, so that the robot drives over
# its flank and roll and pitch are not trivially zero.
name: smoke_hill
description: Gaussian hill beside a short straight task
robot: ../../worlds/robots/scout2.yaml
terrain:
  generator: gaussian_hill
  size: [12, 8]
  resolution: 0.1
  height: 0.8
  sigma: 1.5
  center: [6.0, 5.0]
tasks:
  - {name: flank, start: [2.0, 3.5, 0.0], goal: [9.0, 3.5]}
