problem: craig-6.7-planar-rr
student: demo2
answers:
  M: [["l2^2*m2 + 2*l1*l2*m2*c2 + l1^2*(m1 + m2)", "l2^2*m2 + l1*l2*m2*c2"],
      ["l2^2*m2 + l1*l2*m2*c2", "2*l2^2*m2"]]
  V: [-m2*l1*l2*s2*theta2_dot^2, m2*l1*l2*s2*theta1_dot^2 + 0*theta1_ddot]
  G: [m2*l2*g*c12 + (m1 + m2)*l1*g*c1, -m2*l2*g*c12]
