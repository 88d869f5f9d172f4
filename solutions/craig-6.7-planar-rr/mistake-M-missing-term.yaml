# M11 leaves out m2 l1^2 (the tip mass also rides on link 1's radius): M partial with missing_term.
problem: craig-6.7-planar-rr
student: mistake-M-missing-term
answers:
  M:
    - ["m1*l1^2 + m2*l2^2 + 2*m2*l1*l2*cos(theta2)", "m2*l2^2 + m2*l1*l2*cos(theta2)"]
    - ["m2*l2^2 + m2*l1*l2*cos(theta2)", "m2*l2^2"]
