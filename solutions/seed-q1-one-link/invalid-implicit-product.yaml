# "2c" and "(b+2ct)" written without '*': wd1 and vdc1 invalid.
problem: seed-q1-one-link
student: invalid-implicit-product
answers:
  wd1: [0, 0, "2c"]
  vdc1: ["-2*(b + 2ct)^2", "4*c", 0]
