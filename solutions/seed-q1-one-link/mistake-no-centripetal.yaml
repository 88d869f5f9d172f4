# The w x (w x P) term forgotten, only the tangential wd x P kept: vdc1 partial with zero_given on the X1 entry.
problem: seed-q1-one-link
student: mistake-no-centripetal
answers:
  vdc1: [0, "4*c", 0]
