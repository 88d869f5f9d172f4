# tau with the gravity terms subtracted (gravity taken as +g Y0), M qdd + V right: tau incorrect with gravity_sign.
problem: craig-6.7-planar-rr
student: mistake-tau-gravity-sign
answers:
  tau:
    - "((m1 + m2)*l1^2 + m2*l2^2 + 2*m2*l1*l2*cos(theta2))*theta1_ddot + m2*(l2^2 + l1*l2*cos(theta2))*theta2_ddot - m2*l1*l2*sin(theta2)*(theta2_dot^2 + 2*theta1_dot*theta2_dot) - (m1 + m2)*l1*g*cos(theta1) - m2*l2*g*cos(theta1 + theta2)"
    - "m2*(l2^2 + l1*l2*cos(theta2))*theta1_ddot + m2*l2^2*theta2_ddot + m2*l1*l2*sin(theta2)*theta1_dot^2 - m2*l2*g*cos(theta1 + theta2)"
