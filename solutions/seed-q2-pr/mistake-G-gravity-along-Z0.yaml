# Z0 taken as up (gravity -g Z0) although X0 is up: G1 = (m1 + m2) g, G incorrect with gravity_direction and nonzero_given.
problem: seed-q2-pr
student: mistake-G-gravity-along-Z0
answers:
  G: ["(m1 + m2)*g", 0]
