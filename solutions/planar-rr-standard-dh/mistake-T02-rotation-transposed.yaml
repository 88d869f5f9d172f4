# The rotation block of 0T2 written as 2R0 (transposed), position right: T02 partial with entries_swapped.
problem: planar-rr-standard-dh
student: mistake-T02-rotation-transposed
answers:
  T02: [["cos(theta1 + theta2)", "sin(theta1 + theta2)", 0, "l1*cos(theta1) + l2*cos(theta1 + theta2)"], ["-sin(theta1 + theta2)", "cos(theta1 + theta2)", 0, "l1*sin(theta1) + l2*sin(theta1 + theta2)"], [0, 0, 1, 0], [0, 0, 0, 1]]
