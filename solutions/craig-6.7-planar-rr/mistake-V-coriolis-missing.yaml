# V1 keeps only the centrifugal term, the Coriolis term -2 m2 l1 l2 s2 th1d th2d is dropped: V partial with missing_term.
problem: craig-6.7-planar-rr
student: mistake-V-coriolis-missing
answers:
  V: ["-m2*l1*l2*sin(theta2)*theta2_dot^2", "m2*l1*l2*sin(theta2)*theta1_dot^2"]
