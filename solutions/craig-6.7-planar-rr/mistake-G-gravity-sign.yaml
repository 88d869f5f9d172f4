# Gravity taken as +g Y0 (potential -m g y): every G entry negated, G incorrect with gravity_sign (entries sign_flipped).
problem: craig-6.7-planar-rr
student: mistake-G-gravity-sign
answers:
  G: ["-(m1 + m2)*l1*g*cos(theta1) - m2*l2*g*cos(theta1 + theta2)", "-m2*l2*g*cos(theta1 + theta2)"]
