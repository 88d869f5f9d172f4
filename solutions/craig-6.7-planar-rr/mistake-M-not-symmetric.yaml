# M12 copied with the factor 2 of M11 (2 m2 l1 l2 c2) while M21 is right: M partial with duplicated_term and not_symmetric.
problem: craig-6.7-planar-rr
student: mistake-M-not-symmetric
answers:
  M:
    - ["(m1 + m2)*l1^2 + m2*l2^2 + 2*m2*l1*l2*cos(theta2)", "m2*l2^2 + 2*m2*l1*l2*cos(theta2)"]
    - ["m2*l2^2 + m2*l1*l2*cos(theta2)", "m2*l2^2"]
