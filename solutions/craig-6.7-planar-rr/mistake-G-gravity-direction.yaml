# Gravity taken along -X0 (heights measured along X0, so sines replace cosines): G incorrect with gravity_direction.
problem: craig-6.7-planar-rr
student: mistake-G-gravity-direction
answers:
  G: ["-(m1 + m2)*l1*g*sin(theta1) - m2*l2*g*sin(theta1 + theta2)", "-m2*l2*g*sin(theta1 + theta2)"]
