# Correct, other forms: Craig shorthand c2/s2 for 1R2, "Matrix([[...]])" strings for 0R2 and J, 0R1 as R(th=0) with cos(0), Vx as a row: all answered questions correct.
problem: seed-q3-pr-cartesian
student: correct-forms
answers:
  R01: [["cos(0)", "-sin(0)", 0], ["sin(0)", "cos(0)", 0], [0, 0, 1]]
  R12: [["c2", "-s2", 0], [0, 0, -1], ["s2", "c2", 0]]
  R02: "Matrix([[cos(theta2), -sin(theta2), 0], [0, 0, -1], [sin(theta2), cos(theta2), 0]])"
  P02: "[0, 0, d1]"
  J: "Matrix([[0, 0], [0, 0], [1, 0], [0, 0], [0, -1], [0, 0]])"
  Vx: [[0, 0, 0, 0, 0, 0]]
  Gx: "Matrix([0, 0, 0, 0, 0, 0])"
