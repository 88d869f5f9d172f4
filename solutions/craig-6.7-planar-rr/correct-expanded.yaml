# Correct, every entry multiplied out (Craig eqs. 6.58-6.60; Mx = J^-T M J^-1 = m2*I + m1/s2^2 [c12; s12][c12 s12]): all six questions correct.
problem: craig-6.7-planar-rr
student: correct-expanded
answers:
  M:
    - ["m1*l1^2 + m2*l1^2 + m2*l2^2 + 2*m2*l1*l2*cos(theta2)", "m2*l2^2 + m2*l1*l2*cos(theta2)"]
    - ["m2*l2^2 + m2*l1*l2*cos(theta2)", "m2*l2^2"]
  V:
    - "-m2*l1*l2*sin(theta2)*theta2_dot^2 - 2*m2*l1*l2*sin(theta2)*theta1_dot*theta2_dot"
    - "m2*l1*l2*sin(theta2)*theta1_dot^2"
  G:
    - "m2*l2*g*cos(theta1 + theta2) + m1*l1*g*cos(theta1) + m2*l1*g*cos(theta1)"
    - "m2*l2*g*cos(theta1 + theta2)"
  tau:
    - "m1*l1^2*theta1_ddot + m2*l1^2*theta1_ddot + m2*l2^2*theta1_ddot + 2*m2*l1*l2*cos(theta2)*theta1_ddot + m2*l2^2*theta2_ddot + m2*l1*l2*cos(theta2)*theta2_ddot - m2*l1*l2*sin(theta2)*theta2_dot^2 - 2*m2*l1*l2*sin(theta2)*theta1_dot*theta2_dot + m2*l2*g*cos(theta1 + theta2) + m1*l1*g*cos(theta1) + m2*l1*g*cos(theta1)"
    - "m2*l2^2*theta1_ddot + m2*l1*l2*cos(theta2)*theta1_ddot + m2*l2^2*theta2_ddot + m2*l1*l2*sin(theta2)*theta1_dot^2 + m2*l2*g*cos(theta1 + theta2)"
  J:
    - ["-l1*sin(theta1) - l2*sin(theta1 + theta2)", "-l2*sin(theta1 + theta2)"]
    - ["l1*cos(theta1) + l2*cos(theta1 + theta2)", "l2*cos(theta1 + theta2)"]
  Mx:
    - ["m2 + m1*cos(theta1 + theta2)^2/sin(theta2)^2", "m1*sin(theta1 + theta2)*cos(theta1 + theta2)/sin(theta2)^2"]
    - ["m1*sin(theta1 + theta2)*cos(theta1 + theta2)/sin(theta2)^2", "m2 + m1*sin(theta1 + theta2)^2/sin(theta2)^2"]
