# Potential energy written as -m g y (gravity taken as +g Y0): G incorrect with gravity_sign.
problem: planar-rr-standard-dh
student: mistake-G-gravity-sign
answers:
  G: ["-g*((m1 + m2)*l1*cos(theta1) + m2*l2*cos(theta1 + theta2))", "-g*m2*l2*cos(theta1 + theta2)"]
