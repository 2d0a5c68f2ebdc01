name: r
track: 1e36
