# Only the 3x3 linear-velocity part 0Jv given for the 6x3 Jacobian: J0 shape_mismatch.
problem: puma560-arm3
student: mistake-J0-linear-only
answers:
  J0: [["-a2*sin(theta1)*cos(theta2) - d3*cos(theta1)", "-a2*cos(theta1)*sin(theta2)", 0], ["a2*cos(theta1)*cos(theta2) - d3*sin(theta1)", "-a2*sin(theta1)*sin(theta2)", 0], [0, "-a2*cos(theta2)", 0]]
