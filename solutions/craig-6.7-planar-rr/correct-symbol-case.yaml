# Correct physics but L1, L2 written for l1, l2 (and G for g): J and G accepted as correct, each flagged symbol_case.
problem: craig-6.7-planar-rr
student: correct-symbol-case
answers:
  J: [["-L1*sin(theta1) - L2*sin(theta1 + theta2)", "-L2*sin(theta1 + theta2)"], ["L1*cos(theta1) + L2*cos(theta1 + theta2)", "L2*cos(theta1 + theta2)"]]
  G: ["(m1 + m2)*l1*G*cos(theta1) + m2*l2*G*cos(theta1 + theta2)", "m2*l2*G*cos(theta1 + theta2)"]
