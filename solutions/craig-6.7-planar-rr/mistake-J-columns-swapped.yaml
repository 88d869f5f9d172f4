# The columns of J in the wrong order (joint 2's column first): J incorrect with entries_swapped.
problem: craig-6.7-planar-rr
student: mistake-J-columns-swapped
answers:
  J: [["-l2*sin(theta1 + theta2)", "-l1*sin(theta1) - l2*sin(theta1 + theta2)"], ["l2*cos(theta1 + theta2)", "l1*cos(theta1) + l2*cos(theta1 + theta2)"]]
