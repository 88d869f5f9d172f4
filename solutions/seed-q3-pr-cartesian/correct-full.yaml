# Correct, every question: 1R2 = Rx(90deg) Rz(th2), 0P2 = [0, 0, d1], 0Jv = [Z0, 0], 0Jw = [0, 0Z2] with 0Z2 = [0, -1, 0], J+ = J^T (orthonormal columns) so Mx = J M J^T, Vx = Gx = 0: all ten correct.
problem: seed-q3-pr-cartesian
student: correct-full
answers:
  R01: [[1, 0, 0], [0, 1, 0], [0, 0, 1]]
  R12: [["cos(theta2)", "-sin(theta2)", 0], [0, 0, -1], ["sin(theta2)", "cos(theta2)", 0]]
  R02: [["cos(theta2)", "-sin(theta2)", 0], [0, 0, -1], ["sin(theta2)", "cos(theta2)", 0]]
  P02: [0, 0, "d1"]
  Jv: [[0, 0], [0, 0], [1, 0]]
  Jw: [[0, 0], [0, -1], [0, 0]]
  J: [[0, 0], [0, 0], [1, 0], [0, 0], [0, -1], [0, 0]]
  Mx:
    - [0, 0, 0, 0, 0, 0]
    - [0, 0, 0, 0, 0, 0]
    - [0, 0, "m1 + m2", 0, 0, 0]
    - [0, 0, 0, 0, 0, 0]
    - [0, 0, 0, 0, "Izz2", 0]
    - [0, 0, 0, 0, 0, 0]
  Vx: [0, 0, 0, 0, 0, 0]
  Gx: [0, 0, 0, 0, 0, 0]
