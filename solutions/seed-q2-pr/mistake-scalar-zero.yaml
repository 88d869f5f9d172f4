# "V = 0, G = 0" written as scalars, the way the course solution prints them: V and G shape_mismatch (M correct).
problem: seed-q2-pr
student: mistake-scalar-zero
answers:
  M: [["m1 + m2", 0], [0, "Izz2"]]
  V: 0
  G: 0
