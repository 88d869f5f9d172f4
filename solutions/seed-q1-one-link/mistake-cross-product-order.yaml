# P x wd instead of wd x P for the tangential part: vdc1 partial, the Y1 entry sign_flipped.
problem: seed-q1-one-link
student: mistake-cross-product-order
answers:
  vdc1: ["-2*(b + 2*c*t)^2", "-4*c", 0]
