# Correct, written as row vectors [[x, y, z]] and with the solution's own constants B and C (declared aliases): both correct.
problem: seed-q1-one-link
student: correct-row-vector-aliases
answers:
  wd1: [[0, 0, "2*C"]]
  vdc1: [["-2*(B + 2*C*t)^2", "4*C", 0]]
