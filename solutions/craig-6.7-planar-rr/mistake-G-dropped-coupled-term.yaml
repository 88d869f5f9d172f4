# G1 drops the whole m2 l2 g c12 term (only link 2's own joint feels it, the student thinks): G partial, the physics says missing_term.
problem: craig-6.7-planar-rr
student: mistake-G-dropped-coupled-term
answers:
  G: ["(m1 + m2)*l1*g*cos(theta1)", "m2*l2*g*cos(theta1 + theta2)"]
