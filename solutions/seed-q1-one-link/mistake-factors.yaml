# d^2/dt^2 (c t^2) taken as c, and the COM radius taken as 1 instead of 2: wd1 and vdc1 incorrect with constant_factor.
problem: seed-q1-one-link
student: mistake-factors
answers:
  wd1: [0, 0, "c"]
  vdc1: ["-(b + 2*c*t)^2", "2*c", 0]
