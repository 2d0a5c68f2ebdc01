name: r
com_height: .nan
