# Joint 1 thought to move link 1 only (m2 left out of M11): M partial with missing_term.
problem: seed-q2-pr
student: mistake-M-forgot-m2
answers:
  M: [["m1", 0], [0, "Izz2"]]
