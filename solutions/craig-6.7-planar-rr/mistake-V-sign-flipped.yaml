# V moved to the other side of tau = M qdd + V + G, so both entries have the wrong sign: V incorrect with sign_flipped.
problem: craig-6.7-planar-rr
student: mistake-V-sign-flipped
answers:
  V: ["m2*l1*l2*sin(theta2)*theta2_dot^2 + 2*m2*l1*l2*sin(theta2)*theta1_dot*theta2_dot", "-m2*l1*l2*sin(theta2)*theta1_dot^2"]
