# The course solution's 3x2 "J" (Jv and Jw added row by row) and the 2x2 joint-space M given for Mx: J and Mx shape_mismatch; Vx with 2 entries shape_mismatch.
problem: seed-q3-pr-cartesian
student: mistake-shapes
answers:
  J: [[1, 0], [0, -1], [1, 0]]
  Mx: [["m1 + m2", 0], [0, "Izz2"]]
  Vx: [0, 0]
