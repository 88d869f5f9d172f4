# Correct, with the other spellings of the rates (thetadot1, dtheta2, theta1dot, theta_dot_2, ddtheta1, theta2ddot): V and tau correct.
problem: craig-6.7-planar-rr
student: correct-rate-spellings
answers:
  V:
    - "-m2*l1*l2*sin(theta2)*dtheta2^2 - 2*m2*l1*l2*sin(theta2)*thetadot1*theta_dot_2"
    - "m2*l1*l2*sin(theta2)*theta1dot^2"
  tau:
    - "((m1 + m2)*l1^2 + m2*l2^2 + 2*m2*l1*l2*cos(theta2))*ddtheta1 + (m2*l2^2 + m2*l1*l2*cos(theta2))*theta2ddot - m2*l1*l2*sin(theta2)*(theta2dot^2 + 2*dtheta1*dtheta_2) + (m1 + m2)*l1*g*cos(theta1) + m2*l2*g*cos(theta1 + theta2)"
    - "(m2*l2^2 + m2*l1*l2*cos(theta2))*thetaddot1 + m2*l2^2*theta_ddot2 + m2*l1*l2*sin(theta2)*theta_dot1^2 + m2*l2*g*cos(theta1 + theta2)"
