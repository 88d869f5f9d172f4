# G given as the whole left-over force with a rate in it, G1 = m2 d1d th2d: G partial with contains_velocities and nonzero_given.
problem: seed-q2-pr
student: mistake-G-with-velocities
answers:
  G: ["m2*d1_dot*theta2_dot", 0]
