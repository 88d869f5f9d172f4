# Gravity taken along -Z0 (the arm thought to move in a horizontal plane), so G = 0: G incorrect with zero_given and gravity_direction.
problem: planar-rr-standard-dh
student: mistake-G-arm-horizontal
answers:
  G: [0, 0]
