# Correct but written M1, M2, IZZ2 for m1, m2, Izz2: M correct, flagged symbol_case; V and G correct.
problem: seed-q2-pr
student: correct-symbol-case
answers:
  M: [["M1 + M2", 0], [0, "IZZ2"]]
  V: [0, 0]
  G: [0, 0]
