# V taken as tau - G, so it still holds the M qdd terms: V incorrect with contains_accelerations.
problem: craig-6.7-planar-rr
student: mistake-V-contains-accelerations
answers:
  V:
    - "((m1 + m2)*l1^2 + m2*l2^2 + 2*m2*l1*l2*cos(theta2))*theta1_ddot + m2*(l2^2 + l1*l2*cos(theta2))*theta2_ddot - m2*l1*l2*sin(theta2)*(theta2_dot^2 + 2*theta1_dot*theta2_dot)"
    - "m2*(l2^2 + l1*l2*cos(theta2))*theta1_ddot + m2*l2^2*theta2_ddot + m2*l1*l2*sin(theta2)*theta1_dot^2"
