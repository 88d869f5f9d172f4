# Correct: th = b t + c t^2, thd = b + 2 c t, thdd = 2 c; 1wd1 = [0, 0, 2c], 1vdC1 = wd x P + w x (w x P) with (b + 2ct)^2 multiplied out: both correct.
problem: seed-q1-one-link
student: correct-expanded
answers:
  wd1: [0, 0, "2*c"]
  vdc1: ["-2*b^2 - 8*b*c*t - 8*c^2*t^2", "4*c", 0]
