# The whole homogeneous transform transposed (rows written as columns): T02 incorrect with transposed.
problem: planar-rr-standard-dh
student: mistake-T02-transposed
answers:
  T02: [["cos(theta1 + theta2)", "sin(theta1 + theta2)", 0, 0], ["-sin(theta1 + theta2)", "cos(theta1 + theta2)", 0, 0], [0, 0, 1, 0], ["l1*cos(theta1) + l2*cos(theta1 + theta2)", "l1*sin(theta1) + l2*sin(theta1 + theta2)", 0, 1]]
