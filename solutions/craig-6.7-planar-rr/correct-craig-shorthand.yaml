# Correct, in Craig's shorthand (c1, s2, c12, s12) as the book prints eq. 6.58; M given as a "Matrix([[...]])" string: all six questions correct.
problem: craig-6.7-planar-rr
student: correct-craig-shorthand
answers:
  M: "Matrix([[l2^2*m2 + 2*l1*l2*m2*c2 + l1^2*(m1 + m2), l2^2*m2 + l1*l2*m2*c2], [l2^2*m2 + l1*l2*m2*c2, l2^2*m2]])"
  V: ["-m2*l1*l2*s2*theta2_dot^2 - 2*m2*l1*l2*s2*theta1_dot*theta2_dot", "m2*l1*l2*s2*theta1_dot^2"]
  G: ["m2*l2*g*c12 + (m1 + m2)*l1*g*c1", "m2*l2*g*c12"]
  tau:
    - "m2*l2^2*(theta1_ddot + theta2_ddot) + m2*l1*l2*c2*(2*theta1_ddot + theta2_ddot) + (m1 + m2)*l1^2*theta1_ddot - m2*l1*l2*s2*theta2_dot^2 - 2*m2*l1*l2*s2*theta1_dot*theta2_dot + m2*l2*g*c12 + (m1 + m2)*l1*g*c1"
    - "m2*l1*l2*c2*theta1_ddot + m2*l1*l2*s2*theta1_dot^2 + m2*l2*g*c12 + m2*l2^2*(theta1_ddot + theta2_ddot)"
  J: [["-l1*s1 - l2*s12", "-l2*s12"], ["l1*c1 + l2*c12", "l2*c12"]]
  Mx: [["m2 + m1*c12^2/s2^2", "m1*s12*c12/s2^2"], ["m1*s12*c12/s2^2", "m2 + m1*s12^2/s2^2"]]
