# Correct, factored forms (common factors pulled out, Mx over one denominator): all six questions correct.
problem: craig-6.7-planar-rr
student: correct-factored
answers:
  M:
    - ["(m1 + m2)*l1^2 + m2*l2*(l2 + 2*l1*cos(theta2))", "m2*l2*(l2 + l1*cos(theta2))"]
    - ["m2*l2*(l2 + l1*cos(theta2))", "m2*l2^2"]
  V:
    - "-m2*l1*l2*sin(theta2)*theta2_dot*(2*theta1_dot + theta2_dot)"
    - "m2*l1*l2*sin(theta2)*theta1_dot^2"
  G:
    - "g*((m1 + m2)*l1*cos(theta1) + m2*l2*cos(theta1 + theta2))"
    - "g*m2*l2*cos(theta1 + theta2)"
  tau:
    - "((m1 + m2)*l1^2 + m2*l2*(l2 + 2*l1*cos(theta2)))*theta1_ddot + m2*l2*(l2 + l1*cos(theta2))*theta2_ddot - m2*l1*l2*sin(theta2)*theta2_dot*(2*theta1_dot + theta2_dot) + g*((m1 + m2)*l1*cos(theta1) + m2*l2*cos(theta1 + theta2))"
    - "m2*l2*((l2 + l1*cos(theta2))*theta1_ddot + l2*theta2_ddot + l1*sin(theta2)*theta1_dot^2 + g*cos(theta1 + theta2))"
  J:
    - ["-(l1*sin(theta1) + l2*sin(theta1 + theta2))", "-l2*sin(theta1 + theta2)"]
    - ["l1*cos(theta1) + l2*cos(theta1 + theta2)", "l2*cos(theta1 + theta2)"]
  Mx:
    - ["(m2*sin(theta2)^2 + m1*cos(theta1 + theta2)^2)/sin(theta2)^2", "m1*sin(theta1 + theta2)*cos(theta1 + theta2)/sin(theta2)^2"]
    - ["m1*sin(theta1 + theta2)*cos(theta1 + theta2)/sin(theta2)^2", "(m2*sin(theta2)^2 + m1*sin(theta1 + theta2)^2)/sin(theta2)^2"]
