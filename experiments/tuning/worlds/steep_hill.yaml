# A tuning world that is not Table I's: a Gaussian hill 3 m high (flanks up to 36 deg,
# near the Scout's 35 deg pitch limit) on a 30 x 20 m field, with tasks that pass it
# on either side or cross its shoulder.
name: steep_hill
description: Gaussian hill with flanks near the Scout's tip limit (CAP tuning)
robot: ../../../worlds/robots/scout2.yaml
ground: {mu_longitudinal: 0.6, mu_lateral: 0.6}
terrain:
  generator: gaussian_hill
  size: [30, 20]
  resolution: 0.1
  height: 3.0
  sigma: 2.5
  center: [15.0, 10.0]
tasks:
  - {name: shoulder, start: [3.0, 7.0, 0.0], goal: [27.0, 12.0]}
  - {name: across, start: [15.0, 2.0, 1.571], goal: [15.0, 18.0]}
