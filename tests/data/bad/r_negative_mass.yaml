name: r
mass: -62.0
