# Correct, from omega2 = [0, -th2d, 0] in {0} and 0I2 = 0R2 diag(Ixx2, Iyy2, Izz2) 2R0, whose middle entry is Izz2 (c2^2 + s2^2); V and G as string columns "Matrix([[0], [0]])": all correct.
problem: seed-q2-pr
student: correct-rotated-inertia
answers:
  M: [["m1 + m2", 0], [0, "Izz2*(cos(theta2)^2 + sin(theta2)^2)"]]
  V: "Matrix([[0], [0]])"
  G: ["0", "0"]
