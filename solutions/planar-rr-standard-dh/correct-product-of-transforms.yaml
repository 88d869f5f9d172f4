# Correct: 0T2 = 0T1 1T2 multiplied out without the sum-angle identities (c1 c2 - s1 s2 ...), M written from the tip radius, V factored: all four correct.
problem: planar-rr-standard-dh
student: correct-product-of-transforms
answers:
  M:
    - ["m1*l1^2 + m2*((l1 + l2*cos(theta2))^2 + l2^2*sin(theta2)^2)", "m2*l2*(l2 + l1*cos(theta2))"]
    - ["m2*l2*(l2 + l1*cos(theta2))", "m2*l2^2"]
  V: ["-m2*l1*l2*sin(theta2)*theta2_dot*(2*theta1_dot + theta2_dot)", "m2*l1*l2*sin(theta2)*theta1_dot^2"]
  G: ["g*(m1*l1*cos(theta1) + m2*(l1*cos(theta1) + l2*cos(theta1)*cos(theta2) - l2*sin(theta1)*sin(theta2)))", "g*m2*l2*(cos(theta1)*cos(theta2) - sin(theta1)*sin(theta2))"]
  T02: "Matrix([[cos(theta1)*cos(theta2) - sin(theta1)*sin(theta2), -cos(theta1)*sin(theta2) - sin(theta1)*cos(theta2), 0, l1*cos(theta1) + l2*(cos(theta1)*cos(theta2) - sin(theta1)*sin(theta2))], [sin(theta1)*cos(theta2) + cos(theta1)*sin(theta2), cos(theta1)*cos(theta2) - sin(theta1)*sin(theta2), 0, l1*sin(theta1) + l2*(sin(theta1)*cos(theta2) + cos(theta1)*sin(theta2))], [0, 0, 1, 0], [0, 0, 0, 1]])"
