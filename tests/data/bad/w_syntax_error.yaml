name: w
terrain: {generator: plane, size: [10, 10], resolution: 0.1
tasks: []
