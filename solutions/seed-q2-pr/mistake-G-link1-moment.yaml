# Link 1's weight times its COM offset l1 charged to joint 2: G2 = m1 g l1, G partial with nonzero_given.
problem: seed-q2-pr
student: mistake-G-link1-moment
answers:
  G: [0, "m1*g*l1"]
