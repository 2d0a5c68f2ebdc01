name: r
mass: 62.0
wheel_count: 4
