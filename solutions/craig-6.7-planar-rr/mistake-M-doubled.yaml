# Kinetic energy written m v^2 without the 1/2, so every entry of M is doubled: M incorrect with constant_factor.
problem: craig-6.7-planar-rr
student: mistake-M-doubled
answers:
  M:
    - ["2*(m1 + m2)*l1^2 + 2*m2*l2^2 + 4*m2*l1*l2*cos(theta2)", "2*m2*l2^2 + 2*m2*l1*l2*cos(theta2)"]
    - ["2*m2*l2^2 + 2*m2*l1*l2*cos(theta2)", "2*m2*l2^2"]
