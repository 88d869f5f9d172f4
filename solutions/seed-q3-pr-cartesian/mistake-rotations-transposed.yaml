# 2R1 given for 1R2 and 2R0 for 0R2 (each the transpose): R12 and R02 incorrect with transposed.
problem: seed-q3-pr-cartesian
student: mistake-rotations-transposed
answers:
  R12: [["cos(theta2)", 0, "sin(theta2)"], ["-sin(theta2)", 0, "cos(theta2)"], [0, -1, 0]]
  R02: [["cos(theta2)", 0, "sin(theta2)"], ["-sin(theta2)", 0, "cos(theta2)"], [0, -1, 0]]
