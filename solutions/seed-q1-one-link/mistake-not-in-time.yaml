# Left in terms of the joint rates (thdd1 for 2c, thd1 for b + 2ct) instead of substituting theta1(t): both incorrect with not_in_time.
problem: seed-q1-one-link
student: mistake-not-in-time
answers:
  wd1: [0, 0, "theta1_ddot"]
  vdc1: ["-2*theta1_dot^2", "2*theta1_ddot", 0]
