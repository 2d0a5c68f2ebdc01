name: hillÎ(top
description: a world whose name is not UTF-8
terrain: {generator: plane, size: [4, 4], resolution: 0.1}
