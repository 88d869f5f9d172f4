# The rows of M written in the wrong order (row 2 first): M incorrect with entries_swapped (and it is no longer symmetric).
problem: craig-6.7-planar-rr
student: mistake-M-rows-swapped
answers:
  M:
    - ["m2*l2^2 + m2*l1*l2*cos(theta2)", "m2*l2^2"]
    - ["(m1 + m2)*l1^2 + m2*l2^2 + 2*m2*l1*l2*cos(theta2)", "m2*l2^2 + m2*l1*l2*cos(theta2)"]
