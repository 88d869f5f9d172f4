# wd1 given as the scalar 2c instead of the vector (shape_mismatch); vdc1 right but with T for t (correct, symbol_case).
problem: seed-q1-one-link
student: mistake-scalar-and-case
answers:
  wd1: "2*c"
  vdc1: ["-2*(b + 2*c*T)^2", "4*c", 0]
