# (b + 2ct)^2 expanded as b^2 + 4c^2t^2 (cross term 4bct lost): vdc1 partial with missing_term.
problem: seed-q1-one-link
student: mistake-square-expanded-wrong
answers:
  vdc1: ["-2*b^2 - 8*c^2*t^2", "4*c", 0]
