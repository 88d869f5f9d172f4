# M qdd put into V: V = [(m1 + m2) d1dd, Izz2 th2dd], incorrect with contains_accelerations and nonzero_given.
problem: seed-q2-pr
student: mistake-V-inertial-terms
answers:
  V: ["(m1 + m2)*d1_ddot", "Izz2*theta2_ddot"]
