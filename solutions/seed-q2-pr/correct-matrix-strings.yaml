# Correct: link 1 only slides, link 2's COM is on joint 2's axis (KE = (m1+m2) d1d^2/2 + Izz2 th2d^2/2, heights constant): M = diag(m1+m2, Izz2), V = G = 0, as strings: all correct.
problem: seed-q2-pr
student: correct-matrix-strings
answers:
  M: "Matrix([[m2 + m1, 0], [0, Izz2]])"
  V: "Matrix([0, 0])"
  G: "[0, 0]"
