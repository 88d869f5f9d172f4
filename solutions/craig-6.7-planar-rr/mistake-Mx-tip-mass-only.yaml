# Mx taken as the tip mass alone, m2*I (the elbow mass m1 forgotten): Mx incorrect, the off-diagonal entries zero_given.
problem: craig-6.7-planar-rr
student: mistake-Mx-tip-mass-only
answers:
  Mx: [["m2", 0], [0, "m2"]]
