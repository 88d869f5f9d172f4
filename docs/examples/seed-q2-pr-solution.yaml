# The course's reference solution to Q-2 (EE 368, Assignment #4), transcribed exactly
# as the document writes it:
#   tau = [f1, tau2]^T = M(Theta) Theta_ddot + V(Theta, Theta_dot) + G(Theta),  Theta = [d1, theta2]^T
#   M = [[m1 + m2, 0], [0, Izz2]],  V = 0 = [0, 0]^T,  G = 0 = [0, 0]^T
problem: seed-q2-pr
student: course-reference-solution
answers:
  M: [["m1 + m2", 0], [0, Izz2]]
  V: [0, 0]
  G: [0, 0]
