# A Scout with a pad and a higher centr.498
track: 066666666666666666666666666666668
