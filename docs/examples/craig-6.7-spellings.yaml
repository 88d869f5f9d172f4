problem: craig-6.7-planar-rr
student: demo
answers:
  M: [["L2^2*m2 + 2*l1*l2*m2*c2 + l1^2*(m1 + m2)", "l2^2*m2 + l1*l2*m2*c2"],
      ["l2^2*m2 + l1*l2*m2*c2", "l2^2*m2"]]
  V: "Matrix([[-m2*l1*l2*s2*thetadot2^2 - 2*m2*l1*l2*s2*θ̇1*θ̇2], [m2*l1*l2*s2*θ̇1^2]])"
  G: [m2*l2*g*c12 - (m1 + m2)*l1*g*c1, m2*l2*g*c12]
  tau: [~, ~]
  J: [[-l1*s1 - l2*s12, -l2*s12], [l1*c1 + l2*c12, l2 c12]]
  extra: 1
