# Masses put at the link midpoints (l/2) instead of the frame origins: M incorrect (M22 off by constant_factor 1/4).
problem: planar-rr-standard-dh
student: mistake-M-standard-dh-half-lengths
answers:
  M:
    - ["m1*l1^2/4 + m2*(l1^2 + l2^2/4 + l1*l2*cos(theta2))", "m2*(l2^2/4 + l1*l2*cos(theta2)/2)"]
    - ["m2*(l2^2/4 + l1*l2*cos(theta2)/2)", "m2*l2^2/4"]
