# Only the 3x3 rotation 0R2 given where the 4x4 transform 0T2 is asked: T02 shape_mismatch.
problem: planar-rr-standard-dh
student: mistake-T02-rotation-only
answers:
  T02: [["cos(theta1 + theta2)", "-sin(theta1 + theta2)", 0], ["sin(theta1 + theta2)", "cos(theta1 + theta2)", 0], [0, 0, 1]]
