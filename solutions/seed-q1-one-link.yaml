# The course's reference solution to Q-1 (EE 368, Assignment #4), transcribed exactly
# as the document writes it, including its notation: the document's solution calls
# the trajectory's constants B and C where the question says b and c
# (theta1(t) = Bt + Ct^2, theta1_dot = B + 2Ct, theta1_ddot = 2C).
#   1wd_1  = theta1_ddot 1Z_1 = 2C 1Z_1 = [0, 0, 2C]^T
#   1vd_C1 = [0, 0, 2C] x [2, 0, 0] + [0, 0, theta1_dot] x ([0, 0, theta1_dot] x [2, 0, 0])
#          = [-2(B + 2Ct)^2, 4C, 0]^T
problem: seed-q1-one-link
student: course-reference-solution
answers:
  wd1: [0, 0, "2*C"]
  vdc1: ["-2*(B + 2*C*t)^2", "4*C", 0]
