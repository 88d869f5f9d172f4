# Correct, with thd^2 = (b + 2ct)^2 rewritten as b^2 + 4c(b t + c t^2) (= b^2 + 4c th1) and 2c written d/dt(b + 2ct): both correct.
problem: seed-q1-one-link
student: correct-energy-identity
answers:
  wd1: [0, 0, "2*c"]
  vdc1: ["-2*(b^2 + 4*c*(b*t + c*t^2))", "2*(2*c)", 0]
