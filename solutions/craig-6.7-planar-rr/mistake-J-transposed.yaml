# The Jacobian written column-for-row (J^T): J incorrect with transposed.
problem: craig-6.7-planar-rr
student: mistake-J-transposed
answers:
  J: [["-l1*sin(theta1) - l2*sin(theta1 + theta2)", "l1*cos(theta1) + l2*cos(theta1 + theta2)"], ["-l2*sin(theta1 + theta2)", "l2*cos(theta1 + theta2)"]]
