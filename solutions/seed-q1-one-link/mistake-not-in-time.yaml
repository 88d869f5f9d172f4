# Left in terms of the joint rates (theta1_ddot for 2c, theta1_dot for b + 2ct) instead of substituting theta1(t): read on the trajectory, wd1 is right (with a note to write it in t); vdc1 also has the centripetal term's sign wrong, so it is partial, told not_in_time too.
problem: seed-q1-one-link
student: mistake-not-in-time
answers:
  wd1: [0, 0, "theta1_ddot"]
  vdc1: ["2*theta1_dot^2", "2*theta1_ddot", 0]
