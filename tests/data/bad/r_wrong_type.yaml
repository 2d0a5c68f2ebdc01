name: r
track: wide
