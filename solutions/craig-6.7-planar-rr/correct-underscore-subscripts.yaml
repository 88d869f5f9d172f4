# Correct, with LaTeX-style subscripts theta_1, theta_2 for the angles and theta_1_dot, theta_2_dot for the rates (theta_dot_1 and dtheta_1 are accepted): the physics says G and V correct.
problem: craig-6.7-planar-rr
student: correct-underscore-subscripts
answers:
  G: ["(m1 + m2)*l1*g*cos(theta_1) + m2*l2*g*cos(theta_1 + theta_2)", "m2*l2*g*cos(theta_1 + theta_2)"]
  V: ["-m2*l1*l2*sin(theta2)*(theta_2_dot^2 + 2*theta_1_dot*theta_2_dot)", "m2*l1*l2*sin(theta2)*theta_1_dot^2"]
