# Frame {2} placed at the elbow as in the modified (Craig) convention, so the position lacks the l2 terms: T02 partial; the physics says missing_term in each position entry.
problem: planar-rr-standard-dh
student: mistake-T02-modified-dh-origin
answers:
  T02: [["cos(theta1 + theta2)", "-sin(theta1 + theta2)", 0, "l1*cos(theta1)"], ["sin(theta1 + theta2)", "cos(theta1 + theta2)", 0, "l1*sin(theta1)"], [0, 0, 1, 0], [0, 0, 0, 1]]
