# A Scout with a payload and a higher centre of mass.
name: scout2_loaded
body_length: 0.930
body_width: 0.699
body_height: 0.348
wheelbase: 0.498
track: 0.583
wheel_radius: 0.165
wheel_width: 0.12
mass: 62.0
payload: 20.0
com_height: 0.45
sim:
  track_factor: 1.2
