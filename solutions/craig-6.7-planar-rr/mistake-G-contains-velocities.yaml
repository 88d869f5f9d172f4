# G2 lumped together with the centrifugal term m2 l1 l2 s2 th1d^2: G partial with contains_velocities.
problem: craig-6.7-planar-rr
student: mistake-G-contains-velocities
answers:
  G: ["(m1 + m2)*l1*g*cos(theta1) + m2*l2*g*cos(theta1 + theta2)", "m2*l2*g*cos(theta1 + theta2) + m2*l1*l2*sin(theta2)*theta1_dot^2"]
