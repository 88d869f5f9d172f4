# V1's centrifugal term written with + instead of -: V partial with wrong_term_sign.
problem: craig-6.7-planar-rr
student: mistake-V-wrong-term-sign
answers:
  V: ["m2*l1*l2*sin(theta2)*theta2_dot^2 - 2*m2*l1*l2*sin(theta2)*theta1_dot*theta2_dot", "m2*l1*l2*sin(theta2)*theta1_dot^2"]
