# V2 written with the joint-2 inertia term m2 l2^2 th2dd still in it (contains_accelerations); M correct but with M2, L1, L2 for m2, l1, l2 (correct, symbol_case).
problem: planar-rr-standard-dh
student: mistake-V-accelerations-M-case
answers:
  M: [["M1*L1^2 + M2*(L1^2 + L2^2 + 2*L1*L2*cos(theta2))", "M2*(L2^2 + L1*L2*cos(theta2))"], ["M2*(L2^2 + L1*L2*cos(theta2))", "M2*L2^2"]]
  V: ["-m2*l1*l2*sin(theta2)*(theta2_dot^2 + 2*theta1_dot*theta2_dot)", "m2*l1*l2*sin(theta2)*theta1_dot^2 + m2*l2^2*theta2_ddot"]
