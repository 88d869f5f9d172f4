# G1 forgets that link 1 also carries m2: (m1 + m2) l1 g c1 written m1 l1 g c1. G partial with missing_term.
problem: craig-6.7-planar-rr
student: mistake-G-missing-term
answers:
  G: ["m1*l1*g*cos(theta1) + m2*l2*g*cos(theta1 + theta2)", "m2*l2*g*cos(theta1 + theta2)"]
