# J21 written l1 c1 - l2 c12 (one term's sign wrong, J22 right): J partial; the physics says wrong_term_sign.
problem: craig-6.7-planar-rr
student: mistake-J-wrong-term-sign
answers:
  J: [["-l1*sin(theta1) - l2*sin(theta1 + theta2)", "-l2*sin(theta1 + theta2)"], ["l1*cos(theta1) - l2*cos(theta1 + theta2)", "l2*cos(theta1 + theta2)"]]
