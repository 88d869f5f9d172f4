# Correct, from omega2 = [0, -th2d, 0] in {0} with 0I2 = 0R2 diag(Ixx2, Iyy2, Izz2) 2R0, whose middle entry is Izz2 (c2^2 + s2^2): M correct, V and G correct.
problem: seed-q2-pr
student: correct-rotated-inertia
answers:
  M: [["m1 + m2", 0], [0, "Izz2*(cos(theta2)^2 + sin(theta2)^2)"]]
  V: [0, "(Ixx2 - Ixx2)*d1_dot*theta2_dot"]
  G: ["m1*g*(cos(theta2)^2 + sin(theta2)^2 - 1)", 0]
