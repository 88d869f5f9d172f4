# Correct: the same M, V, G as Craig Example 6.7 (the convention does not change the dynamics), in c1/s2/c12 shorthand, and 0T2 = Rz(th1+th2) with the tip at (l1 c1 + l2 c12, l1 s1 + l2 s12): all four correct.
problem: planar-rr-standard-dh
student: correct-craig-shorthand
answers:
  M: [["l2^2*m2 + 2*l1*l2*m2*c2 + l1^2*(m1 + m2)", "l2^2*m2 + l1*l2*m2*c2"], ["l2^2*m2 + l1*l2*m2*c2", "l2^2*m2"]]
  V: ["-m2*l1*l2*s2*theta2_dot^2 - 2*m2*l1*l2*s2*theta1_dot*theta2_dot", "m2*l1*l2*s2*theta1_dot^2"]
  G: ["m2*l2*g*c12 + (m1 + m2)*l1*g*c1", "m2*l2*g*c12"]
  T02: [["c12", "-s12", 0, "l1*c1 + l2*c12"], ["s12", "c12", 0, "l1*s1 + l2*s12"], [0, 0, 1, 0], [0, 0, 0, 1]]
