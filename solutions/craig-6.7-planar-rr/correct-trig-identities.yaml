# Correct, written with trig identities: sums of angles multiplied out (c12 = c1 c2 - s1 s2), M11 as the squared tip radius, 1/s2^2 as 1/(1 - c2^2) and csc: all six questions correct.
problem: craig-6.7-planar-rr
student: correct-trig-identities
answers:
  M:
    - ["m1*l1^2 + m2*((l1 + l2*cos(theta2))^2 + (l2*sin(theta2))^2)", "m2*(l2^2 + l1*l2*cos(theta2))"]
    - ["m2*l2*(l2 + l1*cos(theta2))", "m2*l2^2*(sin(theta1)^2 + cos(theta1)^2)"]
  V:
    - "-m2*l1*l2*(sin(theta1 + theta2)*cos(theta1) - cos(theta1 + theta2)*sin(theta1))*(theta2_dot^2 + 2*theta1_dot*theta2_dot)"
    - "2*m2*l1*l2*sin(theta2/2)*cos(theta2/2)*theta1_dot^2"
  G:
    - "(m1 + m2)*l1*g*cos(theta1) + m2*l2*g*(cos(theta1)*cos(theta2) - sin(theta1)*sin(theta2))"
    - "m2*l2*g*(cos(theta1)*cos(theta2) - sin(theta1)*sin(theta2))"
  tau:
    - "(m1*l1^2 + m2*(l1^2 + l2^2 + 2*l1*l2*cos(theta2)))*theta1_ddot + m2*(l2^2 + l1*l2*cos(theta2))*theta2_ddot - m2*l1*l2*sin(theta2)*(theta2_dot^2 + 2*theta1_dot*theta2_dot) + (m1 + m2)*l1*g*cos(theta1) + m2*l2*g*(cos(theta1)*cos(theta2) - sin(theta1)*sin(theta2))"
    - "m2*(l2^2 + l1*l2*cos(theta2))*theta1_ddot + m2*l2^2*theta2_ddot + m2*l1*l2*sin(theta2)*theta1_dot^2 + m2*l2*g*(cos(theta1)*cos(theta2) - sin(theta1)*sin(theta2))"
  J:
    - ["-l1*sin(theta1) - l2*(sin(theta1)*cos(theta2) + cos(theta1)*sin(theta2))", "-l2*(sin(theta1)*cos(theta2) + cos(theta1)*sin(theta2))"]
    - ["l1*cos(theta1) + l2*(cos(theta1)*cos(theta2) - sin(theta1)*sin(theta2))", "l2*(cos(theta1)*cos(theta2) - sin(theta1)*sin(theta2))"]
  Mx:
    - ["m2 + m1*cos(theta1 + theta2)^2/(1 - cos(theta2)^2)", "m1*sin(2*theta1 + 2*theta2)/(2*sin(theta2)^2)"]
    - ["m1*sin(2*theta1 + 2*theta2)*csc(theta2)^2/2", "m2 + m1*(1 - cos(theta1 + theta2)^2)*csc(theta2)^2"]
