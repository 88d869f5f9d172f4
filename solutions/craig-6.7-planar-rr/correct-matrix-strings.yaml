# Correct, in other container layouts: M and J as "Matrix([[...]])" / "[[...]]" strings, V as "Matrix([...])", G as a list of one-entry rows, tau as a single row (read as the column): all correct.
problem: craig-6.7-planar-rr
student: correct-matrix-strings
answers:
  M: "Matrix([[m1*l1**2 + m2*(l1**2 + 2*l1*l2*cos(theta2) + l2**2), m2*(l2**2 + l1*l2*cos(theta2))], [m2*(l2**2 + l1*l2*cos(theta2)), m2*l2**2]])"
  V: "Matrix([-m2*l1*l2*sin(theta2)*(2*theta1_dot*theta2_dot + theta2_dot**2), m2*l1*l2*sin(theta2)*theta1_dot**2])"
  G: [["g*(m1*l1*cos(theta1) + m2*(l1*cos(theta1) + l2*cos(theta1 + theta2)))"], ["g*m2*l2*cos(theta1 + theta2)"]]
  tau:
    - ["(m1*l1**2 + m2*(l1**2 + 2*l1*l2*cos(theta2) + l2**2))*theta1_ddot + m2*(l2**2 + l1*l2*cos(theta2))*theta2_ddot - m2*l1*l2*sin(theta2)*(2*theta1_dot*theta2_dot + theta2_dot**2) + g*(m1*l1*cos(theta1) + m2*(l1*cos(theta1) + l2*cos(theta1 + theta2)))", "m2*(l2**2 + l1*l2*cos(theta2))*theta1_ddot + m2*l2**2*theta2_ddot + m2*l1*l2*sin(theta2)*theta1_dot**2 + g*m2*l2*cos(theta1 + theta2)"]
  J: "[[-l1*sin(theta1) - l2*sin(theta1 + theta2), -l2*sin(theta1 + theta2)], [l1*cos(theta1) + l2*cos(theta1 + theta2), l2*cos(theta1 + theta2)]]"
