# The course's reference solution to Q-3 (EE 368, Assignment #4), transcribed exactly
# as the document writes it (c-theta2 and s-theta2 written as cos(θ2) and sin(θ2)).
#   0R_1 = I,  1R_2 = [[cθ2, -sθ2, 0], [0, 0, -1], [sθ2, cθ2, 0]],  0R_2 = 1R_2,  0P_2 = [0, 0, d1]^T
#   0J_v = [[0, 0], [0, 0], [1, 0]]
#   0J_w = [0r_3  0r_3] = [[0, 0], [0, -1], [1, 0]]
#   0J   = [0J_v; 0J_w] = [[1, 0], [0, -1], [1, 0]]     (as printed: a 3x2 matrix)
# The document then gives M_x = J+^T M J+, V_x = J+^T (V - M J+ Jdot Theta_dot) and
# G_x = J+^T G only as formulas, never evaluated, so Mx, Vx and Gx are not answered here.
problem: seed-q3-pr-cartesian
student: course-reference-solution
answers:
  R01: [[1, 0, 0], [0, 1, 0], [0, 0, 1]]
  R12: [["cos(θ2)", "-sin(θ2)", 0], [0, 0, -1], ["sin(θ2)", "cos(θ2)", 0]]
  R02: [["cos(θ2)", "-sin(θ2)", 0], [0, 0, -1], ["sin(θ2)", "cos(θ2)", 0]]
  P02: [0, 0, d1]
  Jv: [[0, 0], [0, 0], [1, 0]]
  Jw: [[0, 0], [0, -1], [1, 0]]
  J: [[1, 0], [0, -1], [1, 0]]
