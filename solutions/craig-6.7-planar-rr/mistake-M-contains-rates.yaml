# The kinetic-energy term m2 l2^2 th2d^2 / 2 written into M22 instead of its coefficient: M partial with contains_rates.
problem: craig-6.7-planar-rr
student: mistake-M-contains-rates
answers:
  M:
    - ["(m1 + m2)*l1^2 + m2*l2^2 + 2*m2*l1*l2*cos(theta2)", "m2*l2^2 + m2*l1*l2*cos(theta2)"]
    - ["m2*l2^2 + m2*l1*l2*cos(theta2)", "m2*l2^2*theta2_dot^2/2"]
